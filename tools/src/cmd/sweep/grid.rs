//! The grid of `swarm sweep`: each `--vary key=v1,v2,...` parsed into an axis, the
//! product of the axes (the first varying slowest), and the directory name of each grid
//! point. A linked axis, `--vary k1,k2=a1:a2,b1:b2`, moves several keys together: it is
//! one axis whose points set every key at once. Errors are bad input naming the spec
//! and the key.
//! Not for: checking the values against the configuration (see `plan`).

use crate::error::{Result, SwarmError};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use swarm_model::config::KEYS;

/// One axis of the grid: its keys (one, or several linked) and its points, each a value
/// per key, in the order given. `sweep.toml` keeps a one-key axis as `key` and `values`
/// (as before linked axes existed, so older sweeps still resume) and a linked one as
/// `keys` and `values`, a list of value lists.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "AxisFile", into = "AxisFile")]
pub(super) struct Axis {
    pub(super) keys: Vec<String>,
    /// Per point of the axis, one value per key.
    pub(super) values: Vec<Vec<String>>,
}

/// How `sweep.toml` writes an [`Axis`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
enum AxisFile {
    One {
        key: String,
        values: Vec<String>,
    },
    Linked {
        keys: Vec<String>,
        values: Vec<Vec<String>>,
    },
}

impl From<AxisFile> for Axis {
    fn from(f: AxisFile) -> Axis {
        match f {
            AxisFile::One { key, values } => Axis {
                keys: vec![key],
                values: values.into_iter().map(|v| vec![v]).collect(),
            },
            AxisFile::Linked { keys, values } => Axis { keys, values },
        }
    }
}

impl From<Axis> for AxisFile {
    fn from(a: Axis) -> AxisFile {
        if a.keys.len() == 1 {
            AxisFile::One {
                key: a.keys[0].clone(),
                values: a.values.into_iter().flatten().collect(),
            }
        } else {
            AxisFile::Linked {
                keys: a.keys,
                values: a.values,
            }
        }
    }
}

/// One grid point: a value for each varied key, in `--vary` order.
pub type Point = Vec<(String, String)>;

/// A run directory name longer than this is replaced by `point-<index>`.
const MAX_NAME: usize = 200;

/// Splits `list` at every `sep` that is not inside `[...]`, `{...}` or quotes; else
/// what is wrong with its brackets or quotes.
fn split_top(list: &str, sep: char) -> std::result::Result<Vec<String>, &'static str> {
    let mut parts = Vec::new();
    let mut depth = 0i64;
    let mut quote: Option<char> = None;
    let mut cur = String::new();
    for c in list.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, c) if c == sep && depth == 0 => {
                parts.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        if depth < 0 {
            return Err("unbalanced `]` or `}`");
        }
        cur.push(c);
    }
    if quote.is_some() || depth != 0 {
        return Err("unclosed quote or bracket");
    }
    parts.push(cur);
    Ok(parts.into_iter().map(|v| v.trim().to_string()).collect())
}

/// A key of `--vary`, checked against the key table.
fn check_key(spec: &str, key: &str) -> Result<()> {
    if key == "seed" {
        return Err(SwarmError::bad(format!(
            "bad --vary `{spec}`: the seed is not a grid key; use --seeds K (run s of every point uses seed = base seed + s, the base seed set with --seed)"
        )));
    }
    if !KEYS.iter().any(|s| s.key == key) {
        let valid: Vec<&str> = KEYS
            .iter()
            .map(|s| s.key)
            .filter(|k| *k != "seed")
            .collect();
        let hint = swarm_model::config::did_you_mean(key, valid.iter().copied())
            .map(|k| format!("did you mean `{k}`? "))
            .unwrap_or_default();
        return Err(SwarmError::bad(format!(
            "bad --vary `{spec}`: unknown key `{key}`; {hint}valid keys: {}",
            valid.join(", ")
        )));
    }
    Ok(())
}

/// Parses one `--vary keys=points` into its axis: `key=v1,v2,...`, or linked,
/// `k1,k2=a1:a2,b1:b2,...` (a point per comma, a value per key within it separated by
/// `:`). Commas and colons inside `[...]`, `{...}` or quotes do not split.
fn parse_vary(spec: &str) -> Result<Axis> {
    let usage = "expected key=v1,v2,... (e.g. --vary flocking.friction=10,20,50) or linked keys k1,k2=a1:a2,b1:b2 (e.g. --vary robot.outer_noise,robot.gps_sigma=0:0,0.2:0.005)";
    let Some((lhs, list)) = spec.split_once('=') else {
        return Err(SwarmError::bad(format!(
            "bad --vary `{spec}`: no `=`; {usage}"
        )));
    };
    let keys: Vec<String> = lhs.split(',').map(|k| k.trim().to_string()).collect();
    if keys.iter().any(String::is_empty) {
        return Err(SwarmError::bad(format!(
            "bad --vary `{spec}`: no key before `=` (or an empty one among linked keys); {usage}"
        )));
    }
    for k in &keys {
        check_key(spec, k)?;
    }
    if let Some(k) = keys
        .iter()
        .enumerate()
        .find_map(|(i, k)| keys[..i].contains(k).then_some(k))
    {
        return Err(SwarmError::bad(format!(
            "bad --vary `{spec}`: `{k}` is linked to itself; name each key once"
        )));
    }
    let what = keys.join(",");
    let points = match split_top(list, ',') {
        Ok(points) => points,
        Err(why) => {
            return Err(SwarmError::bad(format!(
                "bad --vary `{spec}`: {why} in the values of `{what}`"
            )))
        }
    };
    if let Some(i) = points.iter().position(String::is_empty) {
        return Err(SwarmError::bad(format!(
            "bad --vary `{spec}`: value {} of `{what}` is empty; {usage}",
            i + 1
        )));
    }
    let mut values = Vec::new();
    for (i, p) in points.iter().enumerate() {
        let tuple = if keys.len() == 1 {
            vec![p.clone()]
        } else {
            match split_top(p, ':') {
                Ok(t) if t.len() == keys.len() && t.iter().all(|v| !v.is_empty()) => t,
                _ => {
                    return Err(SwarmError::bad(format!(
                        "bad --vary `{spec}`: point {} (`{p}`) of the linked keys `{what}` needs {} values separated by `:`, one per key; {usage}",
                        i + 1,
                        keys.len()
                    )))
                }
            }
        };
        if values.contains(&tuple) {
            return Err(SwarmError::bad(format!(
                "bad --vary `{spec}`: value `{p}` of `{what}` is given twice"
            )));
        }
        values.push(tuple);
    }
    Ok(Axis { keys, values })
}

/// Parses every `--vary` into its axis (key and values), refusing a key varied twice.
pub(super) fn parse_all(vary: &[String]) -> Result<Vec<Axis>> {
    let mut axes: Vec<Axis> = Vec::new();
    for spec in vary {
        let axis = parse_vary(spec)?;
        for key in &axis.keys {
            if axes.iter().any(|a| a.keys.contains(key)) {
                return Err(SwarmError::bad(format!(
                    "bad --vary `{spec}`: `{key}` is varied twice; give all its values in one --vary"
                )));
            }
        }
        axes.push(axis);
    }
    Ok(axes)
}

/// The grid of `--vary` specs: every combination of values, as `(key, value)` pairs in
/// the order the keys were given. The first key varies slowest; no `--vary` at all gives
/// one empty point. Errors name the bad spec and key.
pub fn expand_grid(vary: &[String]) -> Result<Vec<Point>> {
    Ok(product(&parse_all(vary)?))
}

/// Every combination of the axes' points, the first axis varying slowest; a linked
/// axis sets all its keys at each of its points.
pub(super) fn product(axes: &[Axis]) -> Vec<Point> {
    let mut points: Vec<Point> = vec![Vec::new()];
    for Axis { keys, values } in axes {
        points = points
            .into_iter()
            .flat_map(|p| {
                values.iter().map(move |tuple| {
                    let mut q = p.clone();
                    q.extend(keys.iter().cloned().zip(tuple.iter().cloned()));
                    q
                })
            })
            .collect();
    }
    points
}

/// The varied keys of the axes, in `--vary` order (a linked axis's in its order).
pub(super) fn keys(axes: &[Axis]) -> Vec<String> {
    axes.iter().flat_map(|a| a.keys.iter().cloned()).collect()
}

/// A value as a piece of a directory name.
fn sanitise(v: &str) -> String {
    v.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '+' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The directory names of the grid points: `key=value,...`, `base` for the empty point,
/// `point-<index>` when too long, with `~<index>` added where sanitising made two equal.
pub(super) fn point_names(points: &[Point]) -> Vec<String> {
    let mut names: Vec<String> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if p.is_empty() {
                return "base".to_string();
            }
            let n = p
                .iter()
                .map(|(k, v)| format!("{k}={}", sanitise(v)))
                .collect::<Vec<_>>()
                .join(",");
            if n.len() > MAX_NAME {
                format!("point-{i}")
            } else {
                n
            }
        })
        .collect();
    let mut count: HashMap<String, usize> = HashMap::new();
    for n in &names {
        *count.entry(n.clone()).or_default() += 1;
    }
    for (i, n) in names.iter_mut().enumerate() {
        if count.get(n.as_str()).is_some_and(|&c| c > 1) {
            n.push_str(&format!("~{i}"));
        }
    }
    names
}
