//! `swarm.Config`: a resolved, validated configuration built the way `swarm run` builds
//! one (a TOML file or a preset of `scenarios/`, then `--set key=value` overrides in
//! order, every key validated with the CLI's messages), and read back key by key.
//! A Python value given to `set` becomes the text `--set key=TEXT` would take
//! ([`cli_text`]), so a value means in Python what it means on the command line.
//! Not for: the keys and their checks (see `swarm_model::config`).

use crate::error::{config_error, from_model};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyList, PyString};
use swarm_model::config::did_you_mean;
use swarm_model::Config;

/// The presets: the files of `scenarios/`, built in (so that an installed package has
/// them), by name (the file name without `.toml`).
const PRESETS: &[(&str, &str)] = &[
    (
        "fig1-flocking",
        include_str!("../../../scenarios/fig1-flocking.toml"),
    ),
    (
        "fig2-friction",
        include_str!("../../../scenarios/fig2-friction.toml"),
    ),
    (
        "fig2-no-friction",
        include_str!("../../../scenarios/fig2-no-friction.toml"),
    ),
    (
        "fig3-flocking-state",
        include_str!("../../../scenarios/fig3-flocking-state.toml"),
    ),
    (
        "fig3-hovering-state",
        include_str!("../../../scenarios/fig3-hovering-state.toml"),
    ),
    (
        "fig4-range",
        include_str!("../../../scenarios/fig4-range.toml"),
    ),
    (
        "fig4-time-to-target",
        include_str!("../../../scenarios/fig4-time-to-target.toml"),
    ),
    (
        "fig5-car-tracking",
        include_str!("../../../scenarios/fig5-car-tracking.toml"),
    ),
    (
        "fig5-outdoor-flocking",
        include_str!("../../../scenarios/fig5-outdoor-flocking.toml"),
    ),
    (
        "vasarhelyi2018-optimised",
        include_str!("../../../scenarios/vasarhelyi2018-optimised.toml"),
    ),
    (
        "vasarhelyi2018-ordered",
        include_str!("../../../scenarios/vasarhelyi2018-ordered.toml"),
    ),
    (
        "vasarhelyi2018-robotsim-params",
        include_str!("../../../scenarios/vasarhelyi2018-robotsim-params.toml"),
    ),
    (
        "vasarhelyi2018-robotsim",
        include_str!("../../../scenarios/vasarhelyi2018-robotsim.toml"),
    ),
];

/// A configuration of swarm: every key the paper's default unless a file, a preset or
/// `set` changed it.
#[pyclass(module = "swarm._swarm", name = "Config", from_py_object)]
#[derive(Debug, Clone)]
pub struct PyConfig {
    /// The TOML text it was built from (empty for the defaults).
    text: String,
    /// Where the text came from, as the CLI names it before an error (`path: `).
    origin: String,
    /// The `key=value` overrides applied to the text, in order.
    overrides: Vec<String>,
    /// The text with the overrides, resolved and validated.
    cfg: Config,
}

impl PyConfig {
    /// The resolved configuration.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    fn build(
        py: Python<'_>,
        text: String,
        origin: String,
        overrides: Vec<String>,
    ) -> PyResult<PyConfig> {
        let cfg = Config::from_toml_with_overrides(&text, &overrides)
            .map_err(|e| from_model(py, &e, &origin))?;
        Ok(PyConfig {
            text,
            origin,
            overrides,
            cfg,
        })
    }

    /// Itself with `more` overrides applied after its own (all checked together).
    pub fn with(&self, py: Python<'_>, more: Vec<String>) -> PyResult<PyConfig> {
        let mut overrides = self.overrides.clone();
        overrides.extend(more);
        PyConfig::build(py, self.text.clone(), self.origin.clone(), overrides)
    }
}

#[pymethods]
impl PyConfig {
    /// The defaults: every key the paper's value (``swarm run`` without a file).
    #[new]
    fn new() -> PyConfig {
        PyConfig {
            text: String::new(),
            origin: String::new(),
            overrides: Vec::new(),
            cfg: Config::default(),
        }
    }

    /// Reads and validates the TOML file ``path`` (as ``swarm run PATH``); errors name the
    /// file and the key.
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<PyConfig> {
        let text = std::fs::read_to_string(&path).map_err(|e| {
            config_error(
                py,
                format!("cannot read config file {}: {e}", path.display()),
                None,
            )
        })?;
        PyConfig::build(py, text, format!("{}: ", path.display()), Vec::new())
    }

    /// Parses and validates a TOML text (the contents of a configuration file).
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: String) -> PyResult<PyConfig> {
        PyConfig::build(py, text, String::new(), Vec::new())
    }

    /// The preset ``name``: a file of the checkout's ``scenarios/`` (built into the
    /// package), named without ``.toml``, e.g. ``"fig1-flocking"``; see :meth:`presets`.
    #[staticmethod]
    fn preset(py: Python<'_>, name: &str) -> PyResult<PyConfig> {
        let name = name.strip_suffix(".toml").unwrap_or(name);
        let Some((n, text)) = PRESETS.iter().find(|(n, _)| *n == name) else {
            let hint = did_you_mean(name, PRESETS.iter().map(|(n, _)| *n))
                .map(|c| format!("did you mean {c:?}? "))
                .unwrap_or_default();
            let all: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
            return Err(config_error(
                py,
                format!("unknown preset {name:?}; {hint}presets: {}", all.join(", ")),
                None,
            ));
        };
        PyConfig::build(
            py,
            text.to_string(),
            format!("scenarios/{n}.toml: "),
            Vec::new(),
        )
    }

    /// The names of the presets, for :meth:`preset`.
    #[staticmethod]
    fn presets() -> Vec<&'static str> {
        PRESETS.iter().map(|(n, _)| *n).collect()
    }

    /// Sets ``key`` (dotted, e.g. ``"radio.delay"``) to ``value`` (bool, int, float, str,
    /// or a list of numbers), as ``--set key=value`` would, in place; the whole
    /// configuration is checked again, so an error names the key as the CLI does and
    /// leaves the configuration as it was. Keys that must change together (a check across
    /// keys) go in one :meth:`update`.
    fn set(&mut self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let o = format!("{key}={}", cli_text(value)?);
        *self = self.with(py, vec![o])?;
        Ok(())
    }

    /// Sets every ``key: value`` of ``values`` at once, in its order, then checks the
    /// whole configuration (for keys whose checks depend on each other, such as
    /// ``clock.dt`` and ``robot.tau_ctrl``).
    fn update(&mut self, py: Python<'_>, values: &Bound<'_, PyDict>) -> PyResult<()> {
        let mut more = Vec::new();
        for (k, v) in values.iter() {
            let k: String = k.extract()?;
            more.push(format!("{k}={}", cli_text(&v)?));
        }
        *self = self.with(py, more)?;
        Ok(())
    }

    /// The value of ``key`` (dotted) in the resolved configuration: a bool, int, float,
    /// str or list; an unknown key raises :class:`ConfigError` with a did-you-mean.
    fn get<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        let table: toml::Table =
            toml::Table::try_from(&self.cfg).map_err(|e| config_error(py, e.to_string(), None))?;
        let found = match key.split_once('.') {
            None => table.get(key),
            Some((sec, leaf)) => table
                .get(sec)
                .and_then(|s| s.as_table())
                .and_then(|s| s.get(leaf)),
        };
        let known = swarm_model::config::KEYS.iter().any(|s| s.key == key);
        match found {
            Some(v) if known => to_py(py, v),
            _ if known => Ok(py.None().into_bound(py)),
            _ => {
                // The CLI's message for an unknown key of `--set`.
                let e = Config::from_toml_with_overrides("", &[format!("{key}=0")])
                    .expect_err("an unknown key is refused");
                Err(from_model(py, &e, ""))
            }
        }
    }

    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, key)
    }

    fn __setitem__(&mut self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        self.set(py, key, value)
    }

    /// The resolved configuration as TOML (what a run writes to ``config.toml``).
    fn to_toml(&self) -> String {
        self.cfg.to_toml()
    }

    /// The ``--set key=value`` overrides applied so far, in order.
    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.overrides.clone()
    }

    /// A copy that :meth:`set` does not share.
    fn copy(&self) -> PyConfig {
        self.clone()
    }

    fn __copy__(&self) -> PyConfig {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> PyConfig {
        self.clone()
    }

    fn __eq__(&self, other: &PyConfig) -> bool {
        self.cfg.to_toml() == other.cfg.to_toml()
    }

    fn __repr__(&self) -> String {
        format!(
            "swarm.Config(scenario={:?}, agents={}, duration={}, seed={}, clock.mode={:?}{})",
            self.cfg.scenario.name(),
            self.cfg.agents,
            self.cfg.duration,
            self.cfg.seed,
            self.cfg.clock.mode.name(),
            if self.overrides.is_empty() {
                String::new()
            } else {
                format!(", overrides={:?}", self.overrides)
            }
        )
    }
}

/// The text of `value` after `--set key=`: bool `true`/`false`, an int, a float in its
/// shortest round-trip form, a str as a bare word when the CLI would read it as that
/// word and TOML-quoted otherwise, a list or tuple (or array) as `[a, b, c]`.
pub fn cli_text(value: &Bound<'_, PyAny>) -> PyResult<String> {
    if value.is_instance_of::<PyBool>() {
        return Ok(if value.extract::<bool>()? {
            "true"
        } else {
            "false"
        }
        .into());
    }
    if value.is_instance_of::<PyString>() {
        let s: String = value.extract()?;
        let bare = !s.is_empty()
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            && s.starts_with(|c: char| c.is_ascii_alphabetic())
            && !matches!(s.as_str(), "true" | "false" | "inf" | "nan");
        return Ok(if bare {
            s
        } else {
            toml::Value::String(s).to_string()
        });
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(float_text(value.extract()?));
    }
    if let Ok(i) = value.extract::<i64>() {
        return Ok(i.to_string());
    }
    if let Ok(x) = value.extract::<f64>() {
        return Ok(float_text(x));
    }
    if value.is_instance_of::<PyList>() || value.hasattr("__len__")? {
        let items: Vec<String> = value
            .try_iter()?
            .map(|v| cli_text(&v?))
            .collect::<PyResult<_>>()?;
        return Ok(format!("[{}]", items.join(", ")));
    }
    Err(PyTypeError::new_err(format!(
        "a configuration value is a bool, int, float, str or list, not {}",
        value.get_type().name()?
    )))
}

/// A float as TOML reads it back to the same number.
fn float_text(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        // `{:?}` is the shortest round-trip form and always has a `.` or an exponent.
        format!("{x:?}")
    }
}

/// A TOML value as a Python value.
fn to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(x) => x.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(a) => {
            let items: Vec<Bound<'py, PyAny>> =
                a.iter().map(|x| to_py(py, x)).collect::<PyResult<_>>()?;
            PyList::new(py, items)?.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}
