//! Where the flock appears on the screen: the projection (top or side view), what the
//! user chose with the keys (zoom, pan, follow, trails), and the viewport that maps
//! metres to terminal cells (cells are about twice as tall as wide).
//! Not for: drawing (see `draw`).

use super::model::{AgentState, Frame, Scenery};

/// Top view (x, y) or side view (x, z).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Projection {
    Top,
    Side,
}

impl Projection {
    /// The two screen coordinates (right, up) of a point.
    pub fn project(self, p: [f64; 3]) -> (f64, f64) {
        match self {
            Projection::Top => (p[0], p[1]),
            Projection::Side => (p[0], p[2]),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Projection::Top => "top view x-y",
            Projection::Side => "side view x-z",
        }
    }
}

/// What the user chose with the keys.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewState {
    /// 1 = everything fits; 2 = twice as close.
    pub zoom: f64,
    /// Offset of the view's centre from the fitted centre (m), in screen coordinates.
    pub pan: (f64, f64),
    /// Centre on the flock's centre of mass.
    pub follow: bool,
    pub trails: bool,
    pub projection: Projection,
    /// The display is frozen (the run goes on).
    pub paused: bool,
    /// What the title calls the source: a run id or a directory.
    pub title: String,
}

impl ViewState {
    pub fn new(title: &str) -> ViewState {
        ViewState {
            zoom: 1.0,
            pan: (0.0, 0.0),
            follow: false,
            trails: true,
            projection: Projection::Top,
            paused: false,
            title: title.to_string(),
        }
    }

    pub const MAX_ZOOM: f64 = 256.0;
    pub const MIN_ZOOM: f64 = 1.0 / 16.0;

    pub fn zoom_by(&mut self, f: f64) {
        self.zoom = (self.zoom * f).clamp(Self::MIN_ZOOM, Self::MAX_ZOOM);
    }

    /// Pans by a fraction of the visible width / height.
    pub fn pan_by(&mut self, vp: &Viewport, dx: f64, dy: f64) {
        self.pan.0 += dx * vp.m_per_col * vp.cols as f64;
        self.pan.1 += dy * vp.m_per_row() * vp.rows as f64;
    }

    /// Back to the fitted view.
    pub fn reset(&mut self) {
        self.zoom = 1.0;
        self.pan = (0.0, 0.0);
        self.follow = false;
    }
}

/// Terminal cells are about twice as tall as wide.
pub const CELL_ASPECT: f64 = 2.0;

/// The mapping from metres (screen coordinates) to cells of an area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viewport {
    /// The point at the area's centre (m).
    pub centre: (f64, f64),
    /// Metres per column; a row is [`CELL_ASPECT`] times that.
    pub m_per_col: f64,
    pub cols: u16,
    pub rows: u16,
}

impl Viewport {
    pub fn m_per_row(&self) -> f64 {
        self.m_per_col * CELL_ASPECT
    }

    /// The cell (column, row from the top) of a point, if it is inside.
    pub fn cell(&self, (u, v): (f64, f64)) -> Option<(u16, u16)> {
        let c = (u - self.centre.0) / self.m_per_col + self.cols as f64 / 2.0;
        let r = self.rows as f64 / 2.0 - (v - self.centre.1) / self.m_per_row();
        if c.is_finite() && r.is_finite() && c >= 0.0 && r >= 0.0 {
            let (c, r) = (c.floor(), r.floor());
            if c < self.cols as f64 && r < self.rows as f64 {
                return Some((c as u16, r as u16));
            }
        }
        None
    }

    /// The point at the centre of cell (column, row): the inverse of [`Viewport::cell`]
    /// (the tests check one against the other).
    #[cfg(test)]
    pub fn point(&self, col: u16, row: u16) -> (f64, f64) {
        (
            self.centre.0 + (col as f64 + 0.5 - self.cols as f64 / 2.0) * self.m_per_col,
            self.centre.1 - (row as f64 + 0.5 - self.rows as f64 / 2.0) * self.m_per_row(),
        )
    }

    /// The view of `frame` in a `cols` x `rows` area under `st`: everything (scenery and
    /// agents) fits at zoom 1, with a margin.
    pub fn fit(frame: &Frame, st: &ViewState, cols: u16, rows: u16) -> Viewport {
        let pr = st.projection;
        let mut lo = (f64::INFINITY, f64::INFINITY);
        let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        let mut add = |(u, v): (f64, f64)| {
            if u.is_finite() && v.is_finite() {
                lo = (lo.0.min(u), lo.1.min(v));
                hi = (hi.0.max(u), hi.1.max(v));
            }
        };
        match frame.scenery {
            Scenery::Arena { size } => {
                let h = size / 2.0;
                add((-h, -h));
                add((h, h));
            }
            Scenery::Target { pos, r } => {
                let (u, v) = pr.project(pos);
                add((u - r, v - r));
                add((u + r, v + r));
            }
        }
        for a in &frame.agents {
            add(pr.project(a.pos));
        }
        if !lo.0.is_finite() {
            lo = (-1.0, -1.0);
            hi = (1.0, 1.0);
        }
        let (cols, rows) = (cols.max(1), rows.max(1));
        let w = (hi.0 - lo.0).max(1.0) * 1.1;
        let h = (hi.1 - lo.1).max(1.0) * 1.1;
        let m_per_col = (w / cols as f64).max(h / (rows as f64 * CELL_ASPECT)) / st.zoom;
        let fitted = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
        let base = if st.follow {
            centre_of_mass(frame, pr).unwrap_or(fitted)
        } else {
            fitted
        };
        Viewport {
            centre: (base.0 + st.pan.0, base.1 + st.pan.1),
            m_per_col,
            cols,
            rows,
        }
    }
}

/// The centre of mass of the agents in flight (all agents if none is).
pub fn centre_of_mass(frame: &Frame, pr: Projection) -> Option<(f64, f64)> {
    let pick = |only_active: bool| {
        let mut n = 0.0;
        let mut s = (0.0, 0.0);
        for a in &frame.agents {
            if !only_active || a.state == AgentState::Active {
                let (u, v) = pr.project(a.pos);
                s = (s.0 + u, s.1 + v);
                n += 1.0;
            }
        }
        (n > 0.0).then(|| (s.0 / n, s.1 / n))
    };
    pick(true).or_else(|| pick(false))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::{agent, frame};

    #[test]
    fn projection_picks_the_axes() {
        let p = [1.0, 2.0, 3.0];
        assert_eq!(Projection::Top.project(p), (1.0, 2.0));
        assert_eq!(Projection::Side.project(p), (1.0, 3.0));
    }

    #[test]
    fn viewport_maps_points_to_cells_and_back() {
        let vp = Viewport {
            centre: (0.0, 0.0),
            m_per_col: 1.0,
            cols: 40,
            rows: 20,
        };
        assert_eq!(vp.cell((0.0, 0.0)), Some((20, 10)));
        // Up is a smaller row; a row is 2 m.
        assert_eq!(vp.cell((0.0, 2.5)), Some((20, 8)));
        assert_eq!(vp.cell((-20.0, 19.9)), Some((0, 0)));
        assert_eq!(vp.cell((20.0, 0.0)), None);
        assert_eq!(vp.cell((0.0, -20.1)), None);
        assert_eq!(vp.cell((f64::NAN, 0.0)), None);
        for (c, r) in [(0, 0), (39, 19), (7, 13)] {
            assert_eq!(vp.cell(vp.point(c, r)), Some((c, r)));
        }
    }

    #[test]
    fn fit_zoom_pan_and_follow() {
        let f = frame(vec![
            agent([10.0, 0.0, 0.0], [1.0, 0.0, 0.0], AgentState::Active),
            agent([30.0, 10.0, 0.0], [1.0, 0.0, 0.0], AgentState::Active),
        ]);
        let mut st = ViewState::new("t");
        let vp = Viewport::fit(&f, &st, 60, 20);
        // The 100 m arena fits: its corners are inside, the centre is the origin.
        assert_eq!(vp.centre, (0.0, 0.0));
        assert!(vp.cell((-50.0, -50.0)).is_some() && vp.cell((50.0, 50.0)).is_some());
        // 110 m over 20 rows of 2 cells' height: the height decides.
        assert!(
            (vp.m_per_col - 110.0 / 40.0).abs() < 1e-9,
            "{}",
            vp.m_per_col
        );
        st.zoom_by(2.0);
        let z = Viewport::fit(&f, &st, 60, 20);
        assert!((z.m_per_col - vp.m_per_col / 2.0).abs() < 1e-12);
        assert!(
            z.cell((-50.0, -50.0)).is_none(),
            "zoomed in, the corner is out"
        );
        st.pan_by(&z, 0.5, 0.0);
        let p = Viewport::fit(&f, &st, 60, 20);
        assert!((p.centre.0 - z.m_per_col * 30.0).abs() < 1e-9);
        st.reset();
        st.follow = true;
        let c = Viewport::fit(&f, &st, 60, 20);
        assert_eq!(c.centre, (20.0, 5.0));
        // Followed without active agents: centre of all of them.
        let mut g = f.clone();
        g.agents[0].state = AgentState::Down;
        assert_eq!(centre_of_mass(&g, Projection::Top), Some((30.0, 10.0)));
        st.zoom_by(1e9);
        assert_eq!(st.zoom, ViewState::MAX_ZOOM);
    }
}
