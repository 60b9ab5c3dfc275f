//! The agent helper's native half (`swarm.agent`): our agent process (`swarm agent`,
//! over iceoryx2, or `swarm agent --connect …` over zenoh) with a Python object as its
//! controller. The hello, the clock model, the neighbour table, the v_max cap, the
//! broadcast, the three modes, shutdown and signals are the Rust agent's
//! (`swarm_agent::process::main_with`, `swarm_remote::run_agent_with`); at each tick the
//! [`PyController`] takes the GIL, hands Python the tick's [`Own`] and [`Neighbours`]
//! (numpy arrays, reused from tick to tick) and reads back three finite floats. A Python
//! exception, or a wrong return, is printed (the traceback) and ends the agent: its ports
//! closed, exit 1.
//! Not for: the command line's Python side and the config as a dict (see
//! `python/swarm/agent.py`), or what the agent does (see `swarm-agent`).

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyAny;
use std::sync::{Arc, Mutex};
use swarm_agent::controller::Measured;
use swarm_agent::neighbours::NeighbourTable;
use swarm_agent::{Controller, ControllerError};
use swarm_model::{Config, Vec3};

/// What the agent measured of itself at a tick (the arrays are float64, shape (3,)).
/// The object and its arrays are reused at the next tick: copy what you keep.
#[pyclass(module = "swarm._swarm")]
pub struct Own {
    /// This agent's id.
    #[pyo3(get)]
    id: u32,
    /// The tick's simulated time on the agent's clock (s).
    #[pyo3(get)]
    t: f64,
    /// The measured (GPS) position (m).
    #[pyo3(get)]
    pos: Py<PyArray1<f64>>,
    /// The measured velocity (m/s).
    #[pyo3(get)]
    vel: Py<PyArray1<f64>>,
    /// The target's position as sensed (m).
    #[pyo3(get)]
    target: Py<PyArray1<f64>>,
}

#[pymethods]
impl Own {
    fn __repr__(&self, py: Python<'_>) -> String {
        let v = |a: &Py<PyArray1<f64>>| format!("{:?}", a.bind(py).to_vec().unwrap_or_default());
        format!(
            "Own(id={}, t={}, pos={}, vel={}, target={})",
            self.id,
            self.t,
            v(&self.pos),
            v(&self.vel),
            v(&self.target)
        )
    }
}

/// The neighbour table at a tick, one row per neighbour heard, in ascending id: `ids`
/// (uint32, (k,)), `pos` and `vel` (float64, (k, 3)), `sent_at` and `arrived_at`
/// (float64, (k,), on the agent's time line). `len(neighbours)` is k. The object and its
/// arrays are reused at the next tick (while k stays the same): copy what you keep.
#[pyclass(module = "swarm._swarm")]
pub struct Neighbours {
    /// The neighbours' ids, ascending.
    #[pyo3(get)]
    ids: Py<PyArray1<u32>>,
    /// Their positions as last heard (m).
    #[pyo3(get)]
    pos: Py<PyArray2<f64>>,
    /// Their velocities as last heard (m/s).
    #[pyo3(get)]
    vel: Py<PyArray2<f64>>,
    /// When each message was sent, on the sender's clock (s).
    #[pyo3(get)]
    sent_at: Py<PyArray1<f64>>,
    /// When each message arrived (s).
    #[pyo3(get)]
    arrived_at: Py<PyArray1<f64>>,
    k: usize,
}

#[pymethods]
impl Neighbours {
    fn __len__(&self) -> usize {
        self.k
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Neighbours(ids={:?})",
            self.ids.bind(py).to_vec().unwrap_or_default()
        )
    }
}

impl Neighbours {
    fn new(py: Python<'_>, k: usize) -> Neighbours {
        Neighbours {
            ids: PyArray1::zeros(py, k, false).unbind(),
            pos: PyArray2::zeros(py, [k, 3], false).unbind(),
            vel: PyArray2::zeros(py, [k, 3], false).unbind(),
            sent_at: PyArray1::zeros(py, k, false).unbind(),
            arrived_at: PyArray1::zeros(py, k, false).unbind(),
            k,
        }
    }
}

/// The Python objects a tick hands over, kept from one tick to the next.
struct Buffers {
    own: Py<Own>,
    neighbours: Py<Neighbours>,
}

/// A controller that calls a Python callable `f(own, neighbours) -> (vx, vy, vz)`.
pub struct PyController {
    call: Py<PyAny>,
    /// Its buffers (the GIL serialises the ticks; the lock is never contended).
    buffers: Mutex<Buffers>,
}

impl std::fmt::Debug for PyController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("PyController")
    }
}

fn write3(a: &Py<PyArray1<f64>>, py: Python<'_>, v: &Vec3) -> PyResult<()> {
    let a = a.bind(py);
    let mut w = a.try_readwrite()?;
    w.as_slice_mut()?.copy_from_slice(&[v.x, v.y, v.z]);
    Ok(())
}

impl PyController {
    /// `call` for agent `id`, with its buffers made.
    pub fn new(py: Python<'_>, id: u32, call: Py<PyAny>) -> PyResult<PyController> {
        let z = || PyArray1::<f64>::zeros(py, 3, false).unbind();
        let own = Own {
            id,
            t: 0.0,
            pos: z(),
            vel: z(),
            target: z(),
        };
        Ok(PyController {
            call,
            buffers: Mutex::new(Buffers {
                own: Py::new(py, own)?,
                neighbours: Py::new(py, Neighbours::new(py, 0))?,
            }),
        })
    }

    /// Fills the buffers with the tick's inputs.
    fn fill(
        &self,
        py: Python<'_>,
        b: &mut Buffers,
        own: &Measured,
        table: &NeighbourTable,
    ) -> PyResult<()> {
        {
            let mut o = b.own.borrow_mut(py);
            o.t = own.t;
            write3(&o.pos, py, &own.pos)?;
            write3(&o.vel, py, &own.vel)?;
            write3(&o.target, py, &own.target)?;
        }
        let k = table.len();
        if b.neighbours.borrow(py).k != k {
            b.neighbours = Py::new(py, Neighbours::new(py, k))?;
        }
        let n = b.neighbours.borrow(py);
        let (ids, pos, vel, sent, arrived) = (
            n.ids.bind(py),
            n.pos.bind(py),
            n.vel.bind(py),
            n.sent_at.bind(py),
            n.arrived_at.bind(py),
        );
        let (mut ids, mut pos, mut vel, mut sent, mut arrived) = (
            ids.try_readwrite()?,
            pos.try_readwrite()?,
            vel.try_readwrite()?,
            sent.try_readwrite()?,
            arrived.try_readwrite()?,
        );
        let (ids, pos, vel, sent, arrived) = (
            ids.as_slice_mut()?,
            pos.as_slice_mut()?,
            vel.as_slice_mut()?,
            sent.as_slice_mut()?,
            arrived.as_slice_mut()?,
        );
        for (i, m) in table.iter().enumerate() {
            ids[i] = m.id;
            pos[3 * i..3 * i + 3].copy_from_slice(&[m.pos.x, m.pos.y, m.pos.z]);
            vel[3 * i..3 * i + 3].copy_from_slice(&[m.vel.x, m.vel.y, m.vel.z]);
            sent[i] = m.sent_at;
            arrived[i] = m.arrived_at;
        }
        Ok(())
    }

    /// One tick with the GIL held: the call and its answer's checks.
    fn tick(
        &self,
        py: Python<'_>,
        own: &Measured,
        table: &NeighbourTable,
    ) -> Result<Vec3, ControllerError> {
        let mut b = self.buffers.lock().unwrap_or_else(|e| e.into_inner());
        let at = || format!(" (at t = {} s)", own.t);
        let raised = |e: PyErr| {
            let name = e
                .get_type(py)
                .name()
                .map(|n| n.to_string())
                .unwrap_or_else(|_| "an exception".into());
            let message = format!("desired_velocity raised {name}: {}{}", e.value(py), at());
            e.display(py);
            flush_stderr(py);
            ControllerError::Failed(message)
        };
        self.fill(py, &mut b, own, table).map_err(raised)?;
        let ret = self
            .call
            .call1(py, (b.own.clone_ref(py), b.neighbours.clone_ref(py)))
            .map_err(raised)?;
        let v = three_floats(ret.bind(py)).map_err(|what| {
            ControllerError::Failed(format!("desired_velocity returned {what}{}", at()))
        })?;
        Ok(Vec3::new(v[0], v[1], v[2]))
    }
}

/// The three finite floats of a controller's answer (a tuple, a list, a numpy array), or
/// what is wrong with it.
fn three_floats(ret: &Bound<'_, PyAny>) -> Result<[f64; 3], String> {
    let repr = || {
        ret.repr()
            .map(|r| r.to_string())
            .unwrap_or_else(|_| "?".into())
    };
    let values: Vec<f64> = if let Ok(a) = ret.cast::<PyArray1<f64>>() {
        a.to_vec()
            .map_err(|_| format!("{}, not (vx, vy, vz)", repr()))?
    } else {
        if ret.is_instance_of::<pyo3::types::PyString>() {
            return Err(format!("{}, not (vx, vy, vz)", repr()));
        }
        ret.extract::<Vec<f64>>().map_err(|_| {
            let t = ret
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default();
            let shape = ret
                .getattr("shape")
                .map(|s| format!(" of shape {}", s))
                .unwrap_or_default();
            format!("a {t}{shape} ({}), not three floats (vx, vy, vz)", repr())
        })?
    };
    if values.len() != 3 {
        return Err(format!(
            "{} values ({}), not three (vx, vy, vz)",
            values.len(),
            repr()
        ));
    }
    if values.iter().any(|v| !v.is_finite()) {
        return Err(format!(
            "a non-finite value ({}): it must be finite",
            repr()
        ));
    }
    Ok([values[0], values[1], values[2]])
}

fn flush_stderr(py: Python<'_>) {
    if let Ok(e) = py.import("sys").and_then(|s| s.getattr("stderr")) {
        let _ = e.call_method0("flush");
    }
}

impl Controller for PyController {
    fn name(&self) -> &'static str {
        "python"
    }

    fn desired_velocity(&self, own: &Measured, neighbours: &NeighbourTable) -> Vec3 {
        // The agent calls `try_desired_velocity`; this infallible form is not used.
        self.try_desired_velocity(own, neighbours)
            .unwrap_or(Vec3::new(f64::NAN, f64::NAN, f64::NAN))
    }

    fn try_desired_velocity(
        &self,
        own: &Measured,
        neighbours: &NeighbourTable,
    ) -> Result<Vec3, ControllerError> {
        Python::attach(|py| self.tick(py, own, neighbours))
    }
}

/// Builds the controller: `factory(config_toml)` returns the callable.
fn make(
    factory: &Py<PyAny>,
    id: u32,
    cfg: &Config,
) -> Result<Arc<dyn Controller>, ControllerError> {
    Python::attach(|py| {
        let built = factory.call1(py, (cfg.to_toml(),)).and_then(|call| {
            let c: Arc<dyn Controller> = Arc::new(PyController::new(py, id, call)?);
            Ok(c)
        });
        built.map_err(|e| {
            let message = format!("{}", e.value(py));
            e.display(py);
            flush_stderr(py);
            ControllerError::Build(message)
        })
    })
}

/// Runs our agent with the controller `factory(config_toml) -> callable` builds, on the
/// command line `argv` (after the program: the four arguments of `--agent-cmd`, or the
/// `--connect …` form); returns the exit code (2 for a bad command line, said on stderr
/// as `PROG: …`). The GIL is released except during the factory and each tick's call;
/// SIGINT and SIGTERM are the agent's (they end it as they end `swarm agent`).
#[pyfunction]
pub fn agent_main(py: Python<'_>, prog: String, argv: Vec<String>, factory: Py<PyAny>) -> i32 {
    if argv.iter().any(|a| a == "--connect") {
        let args = match swarm_remote::ConnectArgs::parse(&argv) {
            Ok(a) => a,
            Err(e) => {
                swarm_ipc::eline!("{prog}: {e}");
                return 2;
            }
        };
        let id = args.id;
        py.detach(move || swarm_remote::run_agent_with(args, |cfg| make(&factory, id, cfg)))
    } else {
        let args = match swarm_ipc::AgentArgs::parse(&argv) {
            Ok(a) => a,
            Err(e) => {
                swarm_ipc::eline!("{prog}: {e}");
                return 2;
            }
        };
        let id = args.id;
        py.detach(move || swarm_agent::process::main_with(args, |cfg| make(&factory, id, cfg)))
    }
}
