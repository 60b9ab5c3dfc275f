//! Sleeping on an iceoryx2 event listener with one poll(2) on its socket, then taking the
//! notifications without blocking. `Listener::timed_wait` of iceoryx2 0.10 switches the
//! Unix-datagram socket to blocking mode, sets its receive timeout and, at the next
//! `try_wait`, switches it back: four system calls more per wait, at every lockstep tick
//! of every agent and every step of the world (docs/PERFORMANCE.md, "One lockstep agent
//! tick"). Here the socket stays non-blocking.
//! Not for: which events mean what (see the world's exchange and the agent's loop).

use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::prelude::*;
use std::time::Duration;

/// Waits until `listener` has a notification, `timeout` passes or a signal arrives, then
/// calls `f` for every notification waiting. Returns how many there were (0 on a
/// timeout or a signal) or the listener's error (`ListenerWaitError::InterruptSignal`
/// when a signal came between the poll and the take).
pub fn wait_and_take<S: Service>(
    listener: &Listener<S>,
    timeout: Duration,
    f: impl FnMut(EventActivation),
) -> Result<u64, ListenerWaitError>
where
    Listener<S>: FileDescriptorBased,
{
    // SAFETY: the descriptor belongs to the listener, which outlives this call.
    let fd = unsafe { listener.file_descriptor().native_handle() };
    // Rounded up to whole ms by poll_fd, so that a wait of less than 1 ms still sleeps
    // instead of spinning; an error (EINTR) only ends the wait early.
    crate::sys::poll_fd(fd, timeout);
    listener.try_wait(f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    #[test]
    fn returns_a_notification_at_once_and_times_out_without_one() {
        let run = crate::run::RunId::new("unitwait");
        {
            let cfg = crate::run::iceoryx_config(&run).unwrap();
            let node = NodeBuilder::new()
                .config(&cfg)
                .create::<ipc::Service>()
                .unwrap();
            waits(&node);
        }
        // Everything of this test's run goes, as a run's files do.
        crate::cleanup::remove_run_files(&crate::cleanup::files_of(&run)).unwrap();
        assert!(std::fs::read_dir(crate::run::SHM_DIR)
            .unwrap()
            .flatten()
            .all(|e| !e.file_name().to_string_lossy().starts_with(&run.0)));
    }

    fn waits(node: &Node<ipc::Service>) {
        let name = ServiceName::new(&format!("wait-test-{}", std::process::id())).unwrap();
        let ev = node
            .service_builder(&name)
            .event()
            .open_or_create()
            .unwrap();
        let listener = ev.listener_builder().create().unwrap();
        let notifier = ev.notifier_builder().create().unwrap();
        notifier
            .notify_with_custom_event_id(EventId::new(3))
            .unwrap();
        let mut got = Vec::new();
        let t = Instant::now();
        let n = wait_and_take(&listener, Duration::from_secs(5), |e| {
            got.push(e.id.as_value())
        })
        .unwrap();
        assert!(
            t.elapsed() < Duration::from_secs(2),
            "a waiting notification ends the wait"
        );
        assert_eq!((n, got), (1, vec![3]));
        let t = Instant::now();
        let n = wait_and_take(&listener, Duration::from_millis(30), |_| {}).unwrap();
        assert_eq!(n, 0);
        assert!(
            t.elapsed() >= Duration::from_millis(25),
            "{:?}",
            t.elapsed()
        );
    }
}
