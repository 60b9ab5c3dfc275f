//! Watching a run as it goes: [`Progress`], the typed value of how far it is, and
//! [`Observer`], what a front end gives a run to be told it (a terminal line, a Python
//! callback, a network bridge).
//! Not for: acting on a run's processes (see `supervisor`'s `Watch`), or drawing the
//! terminal line (see `progress`).

/// How far a run is: its simulated time of its total.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// The simulated time reached (s).
    pub t: f64,
    /// The simulated time of the whole run (`duration`, s).
    pub duration: f64,
}

impl Progress {
    /// The share done, 0 to 1.
    pub fn fraction(&self) -> f64 {
        if self.duration > 0.0 {
            (self.t / self.duration).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }
}

/// What a front end is told while a run goes. Called from the thread that runs it:
/// at every world step in-process, about every 20 ms in a multi-process run once every
/// agent has joined. It must be cheap and must not block.
pub trait Observer {
    /// The run has reached `p`.
    fn progress(&mut self, p: Progress);
}

/// Nobody watching.
impl Observer for () {
    fn progress(&mut self, _: Progress) {}
}

/// A closure watching.
impl<F: FnMut(Progress)> Observer for F {
    fn progress(&mut self, p: Progress) {
        self(p)
    }
}
