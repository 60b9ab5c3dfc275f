//! The grid of `swarm sweep`: each `--vary key=v1,v2,...` parsed into an axis, the
//! product of the axes (the first varying slowest), and the directory name of each grid
//! point. Errors are bad input naming the spec and the key.
//! Not for: checking the values against the configuration (see `plan`).

use crate::error::{Result, SwarmError};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use swarm_model::config::KEYS;

/// One varied key and its values, in the order given (also as `sweep.toml` keeps it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Axis {
    pub(super) key: String,
    pub(super) values: Vec<String>,
}

/// One grid point: a value for each varied key, in `--vary` order.
pub type Point = Vec<(String, String)>;

/// A run directory name longer than this is replaced by `point-<index>`.
const MAX_NAME: usize = 200;

fn bad<T>(message: String) -> Result<T> {
    Err(SwarmError::BadInput(message))
}

/// Splits one `--vary key=v1,v2,...` into its key and values. Commas inside `[...]`,
/// `{...}` or quotes do not split.
fn parse_vary(spec: &str) -> Result<(String, Vec<String>)> {
    let usage = "expected key=v1,v2,..., e.g. --vary flocking.friction=10,20,50";
    let Some((key, list)) = spec.split_once('=') else {
        return bad(format!("bad --vary `{spec}`: no `=`; {usage}"));
    };
    let key = key.trim();
    if key.is_empty() {
        return bad(format!("bad --vary `{spec}`: no key before `=`; {usage}"));
    }
    if key == "seed" {
        return bad(format!(
            "bad --vary `{spec}`: the seed is not a grid key; use --seeds K (run s of every point uses seed = base seed + s, the base seed set with --seed)"
        ));
    }
    if !KEYS.iter().any(|s| s.key == key) {
        let valid: Vec<&str> = KEYS
            .iter()
            .map(|s| s.key)
            .filter(|k| *k != "seed")
            .collect();
        return bad(format!(
            "bad --vary `{spec}`: unknown key `{key}`; valid keys: {}",
            valid.join(", ")
        ));
    }
    let mut values = Vec::new();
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
            (None, ',') if depth == 0 => {
                values.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        if depth < 0 {
            return bad(format!(
                "bad --vary `{spec}`: unbalanced `]` or `}}` in the values of `{key}`"
            ));
        }
        cur.push(c);
    }
    if quote.is_some() || depth != 0 {
        return bad(format!(
            "bad --vary `{spec}`: unclosed quote or bracket in the values of `{key}`"
        ));
    }
    values.push(cur);
    let values: Vec<String> = values.into_iter().map(|v| v.trim().to_string()).collect();
    if let Some(i) = values.iter().position(String::is_empty) {
        return bad(format!(
            "bad --vary `{spec}`: value {} of `{key}` is empty; {usage}",
            i + 1
        ));
    }
    for (i, v) in values.iter().enumerate() {
        if values[..i].contains(v) {
            return bad(format!(
                "bad --vary `{spec}`: value `{v}` of `{key}` is given twice"
            ));
        }
    }
    Ok((key.to_string(), values))
}

/// Parses every `--vary` into its axis (key and values), refusing a key varied twice.
pub(super) fn parse_all(vary: &[String]) -> Result<Vec<Axis>> {
    let mut axes: Vec<Axis> = Vec::new();
    for spec in vary {
        let (key, values) = parse_vary(spec)?;
        if axes.iter().any(|a| a.key == key) {
            return bad(format!(
                "bad --vary `{spec}`: `{key}` is varied twice; give all its values in one --vary"
            ));
        }
        axes.push(Axis { key, values });
    }
    Ok(axes)
}

/// The grid of `--vary` specs: every combination of values, as `(key, value)` pairs in
/// the order the keys were given. The first key varies slowest; no `--vary` at all gives
/// one empty point. Errors name the bad spec and key.
pub fn expand_grid(vary: &[String]) -> Result<Vec<Point>> {
    Ok(product(&parse_all(vary)?))
}

/// Every combination of the axes' values, the first axis varying slowest.
pub(super) fn product(axes: &[Axis]) -> Vec<Point> {
    let mut points: Vec<Point> = vec![Vec::new()];
    for Axis { key, values } in axes {
        points = points
            .into_iter()
            .flat_map(|p| {
                values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push((key.clone(), v.clone()));
                    q
                })
            })
            .collect();
    }
    points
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
