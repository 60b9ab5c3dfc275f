//! What a `--hostile` agent sends before each valid command: one malformed command per
//! rule the world checks. It exists to test that the world refuses them.
//! Not for: the world's checks (see `swarm_world::Rejection`).

use swarm_model::protocol::Command;

/// The malformed commands a hostile agent sends before each valid answer (`free`: the
/// free-mode rules, where a seq must only grow and `tick_at` is checked too).
pub(crate) fn garbage(valid: &Command, v_max: f64, free: bool) -> Vec<Command> {
    let mut out = Vec::new();
    let mut c = *valid;
    c.desired_vel[0] = f64::NAN;
    out.push(c);
    let mut c = *valid;
    c.desired_vel[1] = f64::INFINITY;
    out.push(c);
    let mut c = *valid;
    c.desired_vel = [v_max * 1e6, 0.0, 0.0];
    out.push(c);
    let mut c = *valid;
    c.agent = valid.agent.wrapping_add(1);
    out.push(c);
    let mut c = *valid;
    if free {
        // A repeated seq (seq 0 would be a hello).
        if valid.seq > 1 {
            c.seq = valid.seq - 1;
            out.push(c);
        }
        let mut c = *valid;
        c.tick_at = f64::NAN;
        out.push(c);
    } else {
        c.seq = valid.seq.saturating_sub(1).max(1);
        if c.seq == valid.seq {
            c.seq += 7;
        }
        out.push(c);
    }
    let mut c = *valid;
    c.version = 0xdead;
    out.push(c);
    let mut c = *valid;
    c.next_tick = f64::NAN;
    out.push(c);
    let mut c = *valid;
    c.broadcast.pos = [f64::NEG_INFINITY, 0.0, 0.0];
    out.push(c);
    out
}
