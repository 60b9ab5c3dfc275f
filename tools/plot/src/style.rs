//! How the figures look: numbers as short as they read, value ranges and their
//! margins, a distinct colour per series, and series decimated to what can be seen.
//! Not for: drawing (see `figure`).

use plotters::style::RGBColor;

/// A number as short as it reads: 20 not 20.0, 0.1 not 0.1000000001.
pub(super) fn num(v: f64) -> String {
    if v == v.round() && v.abs() < 1e9 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.4}");
        let t = s.trim_end_matches('0').trim_end_matches('.');
        if t.is_empty() || t == "-0" {
            format!("{v:.3e}")
        } else {
            t.to_string()
        }
    }
}

pub(super) fn min_max(vals: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    vals.into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// `lo..hi` widened by `frac` of its span on both sides (by 1 or 10% when it is empty).
pub(super) fn pad(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    if hi > lo {
        let d = (hi - lo) * frac;
        (lo - d, hi + d)
    } else {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        (lo - d, hi + d)
    }
}

/// A distinct colour for series `i` of `n`: the ten of matplotlib's tab10, then hues.
pub(super) fn colour(i: usize, n: usize) -> RGBColor {
    const TAB10: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    if n <= TAB10.len() {
        let (r, g, b) = TAB10[i % TAB10.len()];
        return RGBColor(r, g, b);
    }
    // Golden-ratio hues, alternating lightness, so neighbours in id differ.
    let h = (i as f64 * 0.618_033_988_749_895).fract();
    let l = if i & 1 == 0 { 0.42 } else { 0.55 };
    hsl_to_rgb(h, 0.75, l)
}

pub(super) fn hsl_to_rgb(h: f64, s: f64, l: f64) -> RGBColor {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let hp = h * 6.0;
    let x = c * (1.0 - (hp % 2.0 - 1.0).abs());
    let (r, g, b) = match hp as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - c / 2.0;
    let to = |v: f64| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    RGBColor(to(r), to(g), to(b))
}

/// At most `max` points of a time series: the minimum and maximum of each bucket, in
/// time order, so spikes (a near collision) survive; first and last points are kept.
pub(super) fn decimate(p: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    if p.len() <= max || max < 4 {
        return p.to_vec();
    }
    let size = p.len().div_ceil(max / 2 - 1);
    let mut out = Vec::with_capacity(max + 2);
    out.push(p[0]);
    for chunk in p.chunks(size) {
        let (mut lo, mut hi) = (0, 0);
        for (i, q) in chunk.iter().enumerate() {
            if q.1 < chunk[lo].1 {
                lo = i;
            }
            if q.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let (a, b) = (lo.min(hi), lo.max(hi));
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out.push(p[p.len() - 1]);
    out
}
