//! Resume points: a world that dies and is restarted from `resume.json` continues the
//! run's files exactly where the resume point says, with every counter and average.

use swarm_model::Config;
use swarm_world::Recorder;
use swarm_world::World;
use swarm_world::{RestoreError, ResumeError, ResumePoint};

/// A deterministic run: no agent ever joins (robots hold their initial velocities, so
/// they cross and collide), no noise (a restart draws GPS errors afresh).
fn config() -> Config {
    let mut c = Config::default();
    c.agents = 6;
    c.duration = 8.0;
    c.robot.outer_noise = 0.0;
    c.robot.gps_sigma = 0.0;
    c.record.interval = 0.5;
    c.record.steady_after = 1.0;
    c
}

/// Records `world` from its current step until `until_step` (or the end).
fn record(world: &mut World, rec: &Recorder, until_step: u64) {
    let total = world.config().total_steps();
    loop {
        let k = world.step();
        if rec.is_due(k) {
            rec.record(world.snapshot()).unwrap();
        }
        if k >= total || k >= until_step {
            break;
        }
        world.advance();
    }
}

#[test]
fn a_restarted_world_continues_the_files_byte_for_byte() {
    let cfg = config();
    // The uninterrupted run.
    let whole = tempfile::tempdir().unwrap();
    let mut w = World::new(&cfg).unwrap();
    let rec = Recorder::start(whole.path(), &cfg).unwrap();
    record(&mut w, &rec, u64::MAX);
    let whole_stats = rec.finish().unwrap();

    // The same run, dying after step 430 (4.3 s): the last recorded row is at 4.0 s.
    let cut = tempfile::tempdir().unwrap();
    let mut w = World::new(&cfg).unwrap();
    let rec = Recorder::start_with(cut.path(), &cfg, true, None).unwrap();
    record(&mut w, &rec, 430);
    rec.finish().unwrap();
    let p = ResumePoint::read(cut.path()).unwrap();
    assert_eq!((p.step, p.t), (400, 4.0));
    assert_eq!(
        p.stats.rows, 8,
        "rows 0.0 .. 3.5 s are before the resume point"
    );
    let metrics = std::fs::read_to_string(cut.path().join("metrics.csv")).unwrap();
    assert!(
        metrics.len() as u64 > p.metrics_bytes,
        "the 4.0 s row is written again"
    );
    assert!(metrics[..p.metrics_bytes as usize].ends_with("\n"));

    // Restart: a fresh world restored from the point records on to the end.
    let mut w = World::new(&cfg).unwrap();
    p.apply(&mut w).unwrap();
    assert_eq!(w.step(), 400);
    let rec = Recorder::start_with(cut.path(), &cfg, true, Some(&p)).unwrap();
    record(&mut w, &rec, u64::MAX);
    let cut_stats = rec.finish().unwrap();

    for f in ["trajectory.csv", "metrics.csv"] {
        let a = std::fs::read(whole.path().join(f)).unwrap();
        let b = std::fs::read(cut.path().join(f)).unwrap();
        assert!(a == b, "{f} differs after the restart");
    }
    assert_eq!(whole_stats, cut_stats);
    assert_eq!(whole_stats.rows, 17);
}

#[test]
fn a_resume_point_that_does_not_fit_the_configuration_is_refused() {
    let cfg = config();
    let dir = tempfile::tempdir().unwrap();
    let mut w = World::new(&cfg).unwrap();
    let rec = Recorder::start_with(dir.path(), &cfg, true, None).unwrap();
    record(&mut w, &rec, 100);
    rec.finish().unwrap();
    let mut p = ResumePoint::read(dir.path()).unwrap();
    let mut other = cfg.clone();
    other.agents = 7;
    let e = p.apply(&mut World::new(&other).unwrap()).unwrap_err();
    assert_eq!(
        e,
        RestoreError::RobotCount {
            point: 6,
            configured: 7
        }
    );
    assert_eq!(
        e.to_string(),
        "the resume point holds 6 robots, the configuration 7"
    );
    p.vel[2][1] = f64::NAN;
    let e = p.apply(&mut World::new(&cfg).unwrap()).unwrap_err();
    assert_eq!(e, RestoreError::NonFinite);
    std::fs::write(dir.path().join("resume.json"), "{\"step\": 3}").unwrap();
    let e = ResumePoint::read(dir.path()).unwrap_err();
    assert!(matches!(e, ResumeError::Parse { .. }), "{e}");
    assert!(e.to_string().contains("not a resume point"), "{e}");
    std::fs::remove_file(dir.path().join("resume.json")).unwrap();
    let e = ResumePoint::read(dir.path()).unwrap_err();
    assert!(matches!(e, ResumeError::Read { .. }), "{e}");
}
