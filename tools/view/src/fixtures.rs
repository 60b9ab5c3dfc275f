//! Test fixtures of the view: a frame of a flocking run, an agent, and a buffer's text.
//! Not for: anything but the view's unit tests (compiled only for them).

use super::model::{Agent, AgentState, Frame, LiveFigures, Scenery};
use ratatui::buffer::Buffer;

pub(super) fn frame(agents: Vec<Agent>) -> Frame {
    Frame {
        t: 12.5,
        duration: 60.0,
        dims: 2,
        agents,
        scenery: Scenery::Arena { size: 100.0 },
        scenario: "flocking",
        psi_scal: 0.9,
        psi_vel: 1.8,
        min_dist: Some(4.25),
        collisions: 3,
        live: Some(LiveFigures {
            alive: 2,
            downs: 1,
            rejoins: 1,
            late_ticks: 7,
            wall_s: 2.5,
            mode: "lockstep",
            joining: false,
        }),
    }
}

pub(super) fn agent(pos: [f64; 3], vel: [f64; 3], state: AgentState) -> Agent {
    Agent { pos, vel, state }
}

pub(super) fn text(buf: &Buffer) -> String {
    let a = buf.area;
    let mut s = String::new();
    for y in a.top()..a.bottom() {
        for x in a.left()..a.right() {
            s.push_str(buf[(x, y)].symbol());
        }
        s.push('\n');
    }
    s
}
