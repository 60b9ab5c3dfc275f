//! A spatial hash grid over a set of points, rebuilt from scratch whenever the points
//! move: radius queries and nearest-neighbour queries in O(1) expected per point at
//! fixed density, instead of all pairs.
//!
//! Used by the radio medium (who is within `r_c`), the collision tracker and the
//! nearest-neighbour order parameters. Cells are hashed into a table twice the number of
//! points, so unbounded space costs nothing; hash collisions only add candidates that
//! the exact distance check then discards. Not for: anything that needs stable ordering
//! across rebuilds beyond what it documents (queries visit points in a deterministic
//! order that depends only on the input).

use crate::vecmath::Vec3;

/// Counting-sort spatial hash: `starts[b]..starts[b+1]` indexes `entries` of bucket `b`.
#[derive(Debug, Default, Clone)]
pub struct SpatialHash {
    cell: f64,
    dims: usize,
    mask: usize,
    starts: Vec<u32>,
    entries: Vec<u32>,
    scratch: Vec<usize>,
}

type Cell = [i64; 3];

impl SpatialHash {
    pub fn new() -> Self {
        Self::default()
    }

    /// Cell size of the last build.
    pub fn cell(&self) -> f64 {
        self.cell
    }

    fn cell_of(&self, p: &Vec3) -> Cell {
        let f = |x: f64| (x / self.cell).floor() as i64;
        if self.dims == 3 {
            [f(p.x), f(p.y), f(p.z)]
        } else {
            [f(p.x), f(p.y), 0]
        }
    }

    fn bucket(&self, c: Cell) -> usize {
        let h = (c[0] as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (c[1] as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
            ^ (c[2] as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
        ((h ^ (h >> 29)) as usize) & self.mask
    }

    /// Rebuilds the grid over `points` with cells of side `cell` (> 0) in `dims` (2 or 3)
    /// dimensions.
    pub fn rebuild(&mut self, points: &[Vec3], cell: f64, dims: usize) {
        assert!(cell > 0.0 && cell.is_finite(), "grid cell must be positive");
        self.cell = cell;
        self.dims = dims;
        let buckets = (points.len() * 2).next_power_of_two().max(16);
        self.mask = buckets - 1;
        self.starts.clear();
        self.starts.resize(buckets + 1, 0);
        self.scratch.clear();
        for p in points {
            let b = self.bucket(self.cell_of(p));
            self.scratch.push(b);
            self.starts[b + 1] += 1;
        }
        for b in 0..buckets {
            self.starts[b + 1] += self.starts[b];
        }
        self.entries.clear();
        self.entries.resize(points.len(), 0);
        let mut fill: Vec<u32> = self.starts[..buckets].to_vec();
        for (i, &b) in self.scratch.iter().enumerate() {
            self.entries[fill[b] as usize] = i as u32;
            fill[b] += 1;
        }
    }

    /// The distinct buckets covering every cell within `reach` cells of `c`, sorted.
    fn buckets_around(&self, c: Cell, reach: i64, out: &mut Vec<usize>) {
        out.clear();
        let zr = if self.dims == 3 { reach } else { 0 };
        for dz in -zr..=zr {
            for dy in -reach..=reach {
                for dx in -reach..=reach {
                    out.push(self.bucket([c[0] + dx, c[1] + dy, c[2] + dz]));
                }
            }
        }
        out.sort_unstable();
        out.dedup();
    }

    /// Calls `f(j, distance²)` once for every point `j` with `|points[j] - p| <= radius`.
    /// `points` must be the slice the grid was built over.
    pub fn for_each_within(
        &self,
        points: &[Vec3],
        p: &Vec3,
        radius: f64,
        buckets: &mut Vec<usize>,
        mut f: impl FnMut(usize, f64),
    ) {
        if points.is_empty() || radius.is_nan() || radius < 0.0 {
            return;
        }
        let reach = ((radius / self.cell).ceil() as i64).max(1);
        self.buckets_around(self.cell_of(p), reach, buckets);
        let r2 = radius * radius;
        for &b in buckets.iter() {
            for &j in &self.entries[self.starts[b] as usize..self.starts[b + 1] as usize] {
                let d2 = (points[j as usize] - p).norm_squared();
                if d2 <= r2 {
                    f(j as usize, d2);
                }
            }
        }
    }

    /// Distance from `points[i]` to its nearest other point, or `None` if alone.
    pub fn nearest_distance(
        &self,
        points: &[Vec3],
        i: usize,
        buckets: &mut Vec<usize>,
    ) -> Option<f64> {
        if points.len() < 2 {
            return None;
        }
        let p = points[i];
        let c = self.cell_of(&p);
        let mut best = f64::INFINITY;
        // Rings of cells at growing Chebyshev distance k. After ring k every unseen point
        // is at least k cells away, so a candidate within k * cell is final.
        let max_rings = 8;
        for k in 1..=max_rings {
            self.buckets_around(c, k, buckets);
            for &b in buckets.iter() {
                for &j in &self.entries[self.starts[b] as usize..self.starts[b + 1] as usize] {
                    let j = j as usize;
                    if j != i {
                        let d2 = (points[j] - p).norm_squared();
                        if d2 < best {
                            best = d2;
                        }
                    }
                }
            }
            let covered = k as f64 * self.cell;
            if best.sqrt() <= covered {
                return Some(best.sqrt());
            }
        }
        // Isolated point: fall back to a scan, exact and rare.
        for (j, q) in points.iter().enumerate() {
            if j != i {
                best = best.min((q - p).norm_squared());
            }
        }
        Some(best.sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute_within(points: &[Vec3], p: &Vec3, r: f64) -> Vec<usize> {
        (0..points.len())
            .filter(|&j| (points[j] - p).norm() <= r)
            .collect()
    }

    fn pseudo_points(n: usize, spread: f64, seed: u64) -> Vec<Vec3> {
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * spread
        };
        (0..n).map(|_| Vec3::new(next(), next(), 0.0)).collect()
    }

    #[test]
    fn within_matches_brute_force_each_point_once() {
        let pts = pseudo_points(300, 200.0, 7);
        let mut g = SpatialHash::new();
        g.rebuild(&pts, 15.0, 2);
        let mut scratch = Vec::new();
        for p in &pts {
            let mut got = Vec::new();
            g.for_each_within(&pts, p, 15.0, &mut scratch, |j, _| got.push(j));
            got.sort();
            assert_eq!(got, brute_within(&pts, p, 15.0));
        }
    }

    #[test]
    fn radius_larger_than_cell_still_exact() {
        let pts = pseudo_points(100, 100.0, 3);
        let mut g = SpatialHash::new();
        g.rebuild(&pts, 5.0, 2);
        let mut scratch = Vec::new();
        let mut got = Vec::new();
        g.for_each_within(&pts, &pts[0], 23.0, &mut scratch, |j, _| got.push(j));
        got.sort();
        assert_eq!(got, brute_within(&pts, &pts[0], 23.0));
    }

    #[test]
    fn nearest_matches_brute_force_including_outliers() {
        let mut pts = pseudo_points(200, 50.0, 11);
        pts.push(Vec3::new(5000.0, -3000.0, 0.0));
        let mut g = SpatialHash::new();
        g.rebuild(&pts, 4.0, 2);
        let mut scratch = Vec::new();
        for i in 0..pts.len() {
            let brute = (0..pts.len())
                .filter(|&j| j != i)
                .map(|j| (pts[j] - pts[i]).norm())
                .fold(f64::INFINITY, f64::min);
            assert_eq!(g.nearest_distance(&pts, i, &mut scratch), Some(brute));
        }
    }

    #[test]
    fn three_dimensional_queries() {
        let pts = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 9.0),
            Vec3::new(0.0, 0.0, 11.0),
        ];
        let mut g = SpatialHash::new();
        g.rebuild(&pts, 10.0, 3);
        let mut scratch = Vec::new();
        let mut got = Vec::new();
        g.for_each_within(&pts, &pts[0], 10.0, &mut scratch, |j, _| got.push(j));
        got.sort();
        assert_eq!(got, vec![0, 1]);
        assert_eq!(g.nearest_distance(&pts, 2, &mut scratch), Some(2.0));
    }
}
