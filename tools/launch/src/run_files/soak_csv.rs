//! `soak.csv`: the health samples of a soak, one row per sample (written by `swarm
//! soak`, drawn by `swarm plot`): its header and the row of one [`Sample`].
//! Not for: taking the samples (see `cmd::soak`) or judging them (the soak's verdict).

use swarm_world::Health;

/// Header of `soak.csv`.
pub const SOAK_HEADER: &str = "wall_s,t,rss_world_kb,rss_world_anon_kb,rss_world_shmem_kb,\
rss_supervisor_kb,rss_agents_sum_kb,\
rss_agents_max_kb,rss_total_kb,fds,shm_bytes,shm_files,agents_running,agents_active,\
agent_ticks,late_ticks,late_tick_rate,latency_p50_us,latency_p99_us,latency_max_us,\
radio_lost,collisions,restarts,rejected_commands,behind_steps";

/// One row of `soak.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub wall_s: f64,
    pub rss_world_kb: u64,
    /// The world's private memory (heap, stacks), where a leak would show.
    pub rss_world_anon_kb: u64,
    /// The world's resident shared memory: grows as it touches more of the run's
    /// segments (bounded by their size, see `shm_bytes`).
    pub rss_world_shmem_kb: u64,
    pub rss_supervisor_kb: u64,
    pub rss_agents_sum_kb: u64,
    pub rss_agents_max_kb: u64,
    pub fds: u64,
    pub shm_bytes: u64,
    pub shm_files: u64,
    pub agents_running: u32,
    pub restarts: u64,
    pub late_tick_rate: f64,
    pub health: Health,
}

impl Sample {
    pub fn rss_total_kb(&self) -> u64 {
        self.rss_world_kb + self.rss_supervisor_kb + self.rss_agents_sum_kb
    }

    /// The row of `soak.csv` (without its newline), in the order of [`SOAK_HEADER`].
    pub fn csv_row(&self) -> String {
        let h = &self.health;
        let lat = |f: fn(&swarm_world::Latency) -> f64| {
            h.latency_us
                .as_ref()
                .map(|l| f(l).to_string())
                .unwrap_or_default()
        };
        format!(
            "{:.3},{:.3},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.6},{},{},{},{},{},{},{},{}",
            self.wall_s,
            h.t,
            self.rss_world_kb,
            self.rss_world_anon_kb,
            self.rss_world_shmem_kb,
            self.rss_supervisor_kb,
            self.rss_agents_sum_kb,
            self.rss_agents_max_kb,
            self.rss_total_kb(),
            self.fds,
            self.shm_bytes,
            self.shm_files,
            self.agents_running,
            h.active,
            h.world.agent_ticks,
            h.world.late_ticks,
            self.late_tick_rate,
            lat(|l| l.p50),
            lat(|l| l.p99),
            lat(|l| l.max),
            h.radio.lost,
            h.collisions,
            self.restarts,
            h.world.rejected_commands,
            h.pacing.behind_steps,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_world::Pacing;

    #[test]
    fn csv_rows_match_the_header() {
        let s = Sample {
            wall_s: 1.0,
            rss_world_kb: 5,
            rss_world_anon_kb: 2,
            rss_world_shmem_kb: 0,
            rss_supervisor_kb: 0,
            rss_agents_sum_kb: 0,
            rss_agents_max_kb: 0,
            fds: 0,
            shm_bytes: 0,
            shm_files: 0,
            agents_running: 0,
            restarts: 0,
            late_tick_rate: 0.0,
            health: Health {
                t: 1.0,
                world: Default::default(),
                radio: Default::default(),
                collisions: 0,
                latency_us: None,
                pacing: Pacing::default(),
                active: 0,
            },
        };
        let row = s.csv_row();
        assert_eq!(row.split(',').count(), SOAK_HEADER.split(',').count());
    }
}
