//! A uniform grid over a set of points, stored as points sorted by cell: radius and
//! nearest-neighbour queries in O(log N + k) at fixed density, instead of all pairs.
//!
//! Used by the radio medium (who is within `r_c`), the collision tracker and the
//! nearest-neighbour order parameters. Cells are keyed `(z, y, x)` and sorted, so the
//! cells `x-k ..= x+k` of one row are contiguous: a binary search finds where they start
//! and a doubling search where they end, and their points are visited without comparing
//! keys;
//! space is unbounded and no cell is visited twice. A grid may be queried with other
//! positions than it was built over (see [`SpatialGrid::for_each_within`]'s `slack`),
//! which lets callers rebuild only when points have moved far (a Verlet skin).
//! Not for: anything that needs more than distances.

use crate::vecmath::Vec3;

/// A cell's key, `(z, y, x)` in cells (`z = 0` in 2D).
pub type Key = [i64; 3];

/// Points sorted by grid cell.
#[derive(Debug, Default, Clone)]
pub struct SpatialGrid {
    cell: f64,
    dims: usize,
    /// Cell keys `(z, y, x)` of the points, sorted (ties by point index).
    keys: Vec<Key>,
    /// `members[k]`: the point whose key is `keys[k]`.
    members: Vec<u32>,
    /// `rebuild`'s scratch: (key, point index) pairs to sort.
    sorting: Vec<(Key, u32)>,
}

impl SpatialGrid {
    pub fn new() -> Self {
        Self::default()
    }

    /// Cell size of the last build.
    pub fn cell(&self) -> f64 {
        self.cell
    }

    fn key(&self, p: &Vec3) -> Key {
        let f = |x: f64| (x / self.cell).floor() as i64;
        if self.dims == 3 {
            [f(p.z), f(p.y), f(p.x)]
        } else {
            [0, f(p.y), f(p.x)]
        }
    }

    /// Rebuilds the grid over `points` with cells of side `cell` (> 0) in `dims` (2 or 3)
    /// dimensions.
    pub fn rebuild(&mut self, points: &[Vec3], cell: f64, dims: usize) {
        assert!(cell > 0.0 && cell.is_finite(), "grid cell must be positive");
        self.cell = cell;
        self.dims = dims;
        self.sorting.clear();
        self.sorting.extend(points.iter().enumerate().map(|(i, p)| {
            let f = |x: f64| (x / cell).floor() as i64;
            let k = if dims == 3 {
                [f(p.z), f(p.y), f(p.x)]
            } else {
                [0, f(p.y), f(p.x)]
            };
            (k, i as u32)
        }));
        self.sorting.sort_unstable();
        self.keys.clear();
        self.keys.extend(self.sorting.iter().map(|e| e.0));
        self.members.clear();
        self.members.extend(self.sorting.iter().map(|e| e.1));
    }

    /// The occupied cells in key order: each cell's key and the range of its points in
    /// [`member`](Self::member) order.
    pub fn occupied_cells(&self) -> Vec<(Key, std::ops::Range<usize>)> {
        let mut cells: Vec<(Key, std::ops::Range<usize>)> = Vec::new();
        for (k, &e) in self.keys.iter().enumerate() {
            match cells.last_mut() {
                Some((key, r)) if *key == e => r.end = k + 1,
                _ => cells.push((e, k..k + 1)),
            }
        }
        cells
    }

    /// The index of the `k`-th point in cell order (the points of a cell of
    /// [`occupied_cells`](Self::occupied_cells) are its range of `k`).
    pub fn member(&self, k: usize) -> usize {
        self.members[k] as usize
    }

    /// Calls `f(j)` for every point in the cells within `reach` cells of `c`, in key
    /// order: per row of cells, a binary search finds its first point and a doubling
    /// search its end, and its points are then visited without comparing keys.
    fn for_each_in_block(&self, c: Key, reach: i64, mut f: impl FnMut(usize)) {
        let zr = if self.dims == 3 { reach } else { 0 };
        for z in c[0] - zr..=c[0] + zr {
            for y in c[1] - reach..=c[1] + reach {
                let lo = [z, y, c[2] - reach];
                let hi = [z, y, c[2] + reach];
                let start = self.keys.partition_point(|k| *k < lo);
                let end = start + count_at_or_below(&self.keys[start..], &hi);
                for &j in &self.members[start..end] {
                    f(j as usize);
                }
            }
        }
    }

    /// Calls `f(j, distance²)` once for every point `j` with `|points[j] - p| <= radius`.
    ///
    /// `points` are the positions to measure, index-aligned with those the grid was built
    /// over; they may have moved since, by at most `slack` each, and the answer is still
    /// exact. `radius < 0` or NaN finds nothing.
    pub fn for_each_within(
        &self,
        points: &[Vec3],
        p: &Vec3,
        radius: f64,
        slack: f64,
        mut f: impl FnMut(usize, f64),
    ) {
        if self.keys.is_empty() || radius.is_nan() || radius < 0.0 {
            return;
        }
        let reach = (((radius + slack) / self.cell).ceil() as i64).max(1);
        let r2 = radius * radius;
        self.for_each_in_block(self.key(p), reach, |j| {
            let d2 = (points[j] - p).norm_squared();
            if d2 <= r2 {
                f(j, d2);
            }
        });
    }

    /// Distance from `points[i]` to its nearest other point, or `None` if alone.
    /// `points` must be the positions the grid was built over.
    pub fn nearest_distance(&self, points: &[Vec3], i: usize) -> Option<f64> {
        if points.len() < 2 {
            return None;
        }
        let p = points[i];
        let c = self.key(&p);
        let mut best = f64::INFINITY;
        // Blocks of growing reach k: afterwards every unseen point is more than k cells
        // away along some axis, hence farther than k * cell, so a candidate within
        // k * cell is final.
        for k in 1..=4 {
            self.for_each_in_block(c, k, |j| {
                if j != i {
                    best = best.min((points[j] - p).norm_squared());
                }
            });
            if best.sqrt() <= k as f64 * self.cell {
                return Some(best.sqrt());
            }
        }
        // Isolated point: an exact scan, rare.
        for (j, q) in points.iter().enumerate() {
            if j != i {
                best = best.min((q - p).norm_squared());
            }
        }
        Some(best.sqrt())
    }
}

/// How many of the sorted `keys` are at or below `hi`: doubling steps from the front,
/// then a binary search between the last two, so a short answer costs a few comparisons
/// however many keys follow it.
fn count_at_or_below(keys: &[Key], hi: &Key) -> usize {
    let mut n = 1;
    while n <= keys.len() && keys[n - 1] <= *hi {
        n *= 2;
    }
    // keys[..n / 2] are at or below `hi`; keys[n - 1], if it exists, is above.
    let lo = n / 2;
    lo + keys[lo..n.min(keys.len())].partition_point(|k| k <= hi)
}

/// The largest distance any point moved between two index-aligned position sets.
pub fn max_displacement(then: &[Vec3], now: &[Vec3]) -> f64 {
    if then.len() != now.len() {
        return f64::INFINITY;
    }
    then.iter()
        .zip(now)
        .map(|(a, b)| (a - b).norm_squared())
        .fold(0.0, f64::max)
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute_within(points: &[Vec3], p: &Vec3, r: f64) -> Vec<usize> {
        (0..points.len())
            .filter(|&j| (points[j] - p).norm() <= r)
            .collect()
    }

    fn pseudo_points(n: usize, spread: f64, seed: u64, dims: usize) -> Vec<Vec3> {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * spread
        };
        (0..n)
            .map(|_| Vec3::new(next(), next(), if dims == 3 { next() } else { 0.0 }))
            .collect()
    }

    #[test]
    fn within_matches_brute_force_each_point_once() {
        for dims in [2, 3] {
            let pts = pseudo_points(300, 200.0, 7, dims);
            let mut g = SpatialGrid::new();
            g.rebuild(&pts, 15.0, dims);
            for p in &pts {
                let mut got = Vec::new();
                g.for_each_within(&pts, p, 15.0, 0.0, |j, _| got.push(j));
                got.sort();
                assert_eq!(got, brute_within(&pts, p, 15.0));
            }
        }
    }

    #[test]
    fn count_at_or_below_equals_a_linear_count() {
        let keys: Vec<Key> = (0..40).map(|i| [0, i / 7, i % 7]).collect();
        for n in 0..=keys.len() {
            let ks = &keys[..n];
            for y in -1..8 {
                for x in -1..8 {
                    let hi = [0, y, x];
                    let linear = ks.iter().take_while(|k| **k <= hi).count();
                    assert_eq!(count_at_or_below(ks, &hi), linear, "{n} keys, hi {hi:?}");
                }
            }
        }
    }

    #[test]
    fn radius_larger_than_cell_still_exact() {
        let pts = pseudo_points(100, 100.0, 3, 2);
        let mut g = SpatialGrid::new();
        g.rebuild(&pts, 5.0, 2);
        let mut got = Vec::new();
        g.for_each_within(&pts, &pts[0], 23.0, 0.0, |j, _| got.push(j));
        got.sort();
        assert_eq!(got, brute_within(&pts, &pts[0], 23.0));
    }

    #[test]
    fn moved_points_within_slack_are_still_found_exactly() {
        let built = pseudo_points(400, 300.0, 5, 2);
        let moved = pseudo_points(400, 4.0, 6, 2); // offsets of at most 2.83 m
        let now: Vec<Vec3> = built.iter().zip(&moved).map(|(a, b)| a + b).collect();
        let slack = max_displacement(&built, &now);
        assert!(slack < 3.0);
        let mut g = SpatialGrid::new();
        g.rebuild(&built, 20.0, 2);
        for p in &now {
            let mut got = Vec::new();
            g.for_each_within(&now, p, 20.0, slack, |j, _| got.push(j));
            got.sort();
            assert_eq!(got, brute_within(&now, p, 20.0));
        }
    }

    #[test]
    fn nearest_matches_brute_force_including_outliers() {
        let mut pts = pseudo_points(200, 50.0, 11, 2);
        pts.push(Vec3::new(5000.0, -3000.0, 0.0));
        let mut g = SpatialGrid::new();
        g.rebuild(&pts, 4.0, 2);
        for i in 0..pts.len() {
            let brute = (0..pts.len())
                .filter(|&j| j != i)
                .map(|j| (pts[j] - pts[i]).norm())
                .fold(f64::INFINITY, f64::min);
            assert_eq!(g.nearest_distance(&pts, i), Some(brute));
        }
    }

    #[test]
    fn three_dimensional_queries() {
        let pts = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 9.0),
            Vec3::new(0.0, 0.0, 11.0),
        ];
        let mut g = SpatialGrid::new();
        g.rebuild(&pts, 10.0, 3);
        let mut got = Vec::new();
        g.for_each_within(&pts, &pts[0], 10.0, 0.0, |j, _| got.push(j));
        got.sort();
        assert_eq!(got, vec![0, 1]);
        assert_eq!(g.nearest_distance(&pts, 2), Some(2.0));
    }

    #[test]
    fn negative_or_nan_radius_finds_nothing() {
        let pts = vec![Vec3::zeros(), Vec3::new(1.0, 0.0, 0.0)];
        let mut g = SpatialGrid::new();
        g.rebuild(&pts, 1.0, 2);
        let mut n = 0;
        g.for_each_within(&pts, &pts[0], -1.0, 0.0, |_, _| n += 1);
        g.for_each_within(&pts, &pts[0], f64::NAN, 0.0, |_, _| n += 1);
        assert_eq!(n, 0);
    }
}
