//! The figures of one finished run of a sweep, read back from its `summary.json`
//! exactly as written (numbers parsed from their text), and which of them
//! `sweep-summary.csv` averages.
//! Not for: writing `summary.json` (see `rundir::summary`) or the CSVs (see `results`).

use std::collections::HashMap;
use std::path::Path;

/// The metrics of `sweep.csv` that are averaged in `sweep-summary.csv` (new ones are
/// appended, so that readers of the older columns keep working).
pub(super) const METRICS: [&str; 10] = [
    "psi_scal_mean",
    "psi_vel_mean",
    "mean_nn_dist_mean",
    "min_dist_min",
    "collisions",
    "target_reached_s",
    "psi_scal_flocking_mean",
    "psi_vel_flocking_mean",
    "aoi_mean_s",
    "aoi_p99_s",
];

/// The figures of one finished run, as read back from its `summary.json`.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Figures {
    pub(super) status: String,
    pub(super) psi_scal_mean: Option<f64>,
    pub(super) psi_vel_mean: Option<f64>,
    pub(super) mean_nn_dist_mean: Option<f64>,
    pub(super) min_dist_min: Option<f64>,
    pub(super) collisions: u64,
    pub(super) target_reached_s: Option<f64>,
    pub(super) psi_scal_flocking_mean: Option<f64>,
    pub(super) psi_vel_flocking_mean: Option<f64>,
    /// `age_of_information_s.mean` and `.p99`.
    pub(super) aoi_mean_s: Option<f64>,
    pub(super) aoi_p99_s: Option<f64>,
    pub(super) sim_s: f64,
    pub(super) wall_s: f64,
}

/// The raw text of each member of the top-level object of `text`, which must already
/// be known to be valid JSON. `None` if it is not an object.
fn json_members(text: &str) -> Option<HashMap<String, &str>> {
    let b = text.as_bytes();
    let ws = |mut i: usize| {
        while b.get(i).is_some_and(|c| c.is_ascii_whitespace()) {
            i += 1;
        }
        i
    };
    // Index just past the string starting at `i` (a quote).
    let string_end = |mut i: usize| -> Option<usize> {
        i += 1;
        loop {
            match b.get(i)? {
                b'\\' => i += 2,
                b'"' => return Some(i + 1),
                _ => i += 1,
            }
        }
    };
    let mut members = HashMap::new();
    let mut i = ws(0);
    if b.get(i) != Some(&b'{') {
        return None;
    }
    i = ws(i + 1);
    while b.get(i) == Some(&b'"') {
        let key_end = string_end(i)?;
        let key = text.get(i + 1..key_end - 1)?.to_string();
        i = ws(key_end);
        if b.get(i) != Some(&b':') {
            return None;
        }
        let start = ws(i + 1);
        i = start;
        let mut depth = 0usize;
        loop {
            match *b.get(i)? {
                b'"' => i = string_end(i)?,
                b'{' | b'[' => {
                    depth += 1;
                    i += 1;
                }
                b'}' | b']' if depth > 0 => {
                    depth -= 1;
                    i += 1;
                }
                b',' | b'}' | b']' if depth == 0 => break,
                _ => i += 1,
            }
        }
        members.insert(key, text.get(start..i)?.trim());
        i = ws(i);
        if b.get(i) == Some(&b',') {
            i = ws(i + 1);
        }
    }
    Some(members)
}

impl Figures {
    /// Reads `summary.json`. Numbers are parsed from their text by Rust's exact parser
    /// (serde_json's default float parsing can be one ulp off), so the CSVs carry the
    /// very values of the file.
    fn from_json(text: &str) -> std::result::Result<Figures, String> {
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
        let m = json_members(text).ok_or("not a JSON object")?;
        let raw = |k: &str| m.get(k).copied().ok_or(format!("no `{k}`"));
        let num = |k: &str| -> std::result::Result<Option<f64>, String> {
            match raw(k)? {
                "null" => Ok(None),
                t => t
                    .parse::<f64>()
                    .map(Some)
                    .map_err(|_| format!("`{k}` is not a number")),
            }
        };
        let req = |k: &str| num(k)?.ok_or(format!("`{k}` is null"));
        // Keys added later: absent in the summaries of older runs.
        let newer = |k: &str| if m.contains_key(k) { num(k) } else { Ok(None) };
        let aoi = |k: &str| -> std::result::Result<Option<f64>, String> {
            match m.get("age_of_information_s").copied() {
                None | Some("null") => Ok(None),
                Some(t) => json_members(t)
                    .and_then(|a| a.get(k).and_then(|x| x.parse::<f64>().ok()))
                    .map(Some)
                    .ok_or(format!("`age_of_information_s.{k}` is not a number")),
            }
        };
        Ok(Figures {
            status: v["status"].as_str().ok_or("no `status`")?.to_string(),
            psi_scal_mean: num("psi_scal_mean")?,
            psi_vel_mean: num("psi_vel_mean")?,
            mean_nn_dist_mean: num("mean_nn_dist_mean")?,
            min_dist_min: num("min_dist_min")?,
            collisions: raw("collisions")?
                .parse()
                .map_err(|_| "`collisions` is not a count".to_string())?,
            target_reached_s: num("target_reached_s")?,
            psi_scal_flocking_mean: newer("psi_scal_flocking_mean")?,
            psi_vel_flocking_mean: newer("psi_vel_flocking_mean")?,
            aoi_mean_s: aoi("mean")?,
            aoi_p99_s: aoi("p99")?,
            sim_s: req("sim_s")?,
            wall_s: req("wall_s")?,
        })
    }

    /// The value of [`METRICS`]`[i]`.
    pub(super) fn metric(&self, i: usize) -> Option<f64> {
        match i {
            0 => self.psi_scal_mean,
            1 => self.psi_vel_mean,
            2 => self.mean_nn_dist_mean,
            3 => self.min_dist_min,
            4 => Some(self.collisions as f64),
            5 => self.target_reached_s,
            6 => self.psi_scal_flocking_mean,
            7 => self.psi_vel_flocking_mean,
            8 => self.aoi_mean_s,
            _ => self.aoi_p99_s,
        }
    }
}

/// The figures of the run in `dir`, from its `summary.json`.
pub(super) fn read_summary(dir: &Path) -> std::result::Result<Figures, String> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    Figures::from_json(&text).map_err(|e| format!("cannot read {}: {e}", path.display()))
}
