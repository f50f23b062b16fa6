//! `arns.SkinContact` and `arns.Skin`: a nervous skin of named tissue patches, several
//! contacts at once, stepped by the caller's loop (one call per control step T_s).
//!
//! `arns-core`'s [`Skin`] does the work (slots, classes per patch, the robot class, one
//! controller); this module names the patches, converts the arguments as `nervous.rs` does
//! (shapes checked before anything is stepped, values checked by `arns-core`: a fault) and
//! reads the patch settings with the rules of a scenario's `robot.patches.<name>`.

use arns_core::spiking::Channel;
use arns_core::{Output, RobotState, Skin, SkinContact};
use arns_io::replay as io;
use nalgebra::{DMatrix, Vector3};
use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use crate::arrays::{fill_matrix, vector, vector3};
use crate::config::Config;
use crate::errors::{value_error, ConfigError, StimulusError};

mod contact;
mod setup;

pub use contact::PySkinContact;
use setup::{patch_spec, task_pose, type_name};

/// A contact of a step once its arguments are read (its J_c is in the skin's pool).
#[derive(Debug, Clone, Copy)]
struct Touch {
    patch: usize,
    key: u64,
    depth_m: f64,
    object_radius_m: f64,
    u_c: Vector3<f64>,
}

/// A `ValueError` about `contacts[i]`'s `field`, its message naming both; other errors as
/// they are.
fn in_contact(py: Python<'_>, e: PyErr, i: usize, field: &str) -> PyErr {
    if !e.is_instance_of::<PyValueError>(py) {
        return e;
    }
    let message = e.value(py).to_string();
    if message.starts_with(&format!("{field}:")) {
        value_error(format!("contacts[{i}].{message}"))
    } else {
        value_error(format!("contacts[{i}].{field}: {message}"))
    }
}

/// A nervous skin of named tissue patches: several contacts at once, a pain class per patch,
/// the robot's class across them, and the pain-based impedance controller (Eq. (15)) driven
/// by every contact.
///
/// `Skin(config, patches, q_task, dt)`: `config` (an `arns.Config`) gives the controller and
/// the thermal channel; `patches` maps each patch's name to its settings, in order (a dict
/// keeps its insertion order): None for the robot's own tissue, spiking model and thresholds
/// with 4 contact slots, or a mapping as a scenario's `robot.patches.<name>` — `tissue`,
/// `spiking`, `interpretation` (the JSON of those sections of `config`, each complete; the
/// robot's where left out), `max_contacts` (1..=64, default 4; more contacts at once on the
/// patch are not felt, the shallowest new ones, and are counted in `overflow`); a scenario's
/// `geoms`, `bodies` and `group` are accepted and ignored (the caller maps its contacts to
/// patches). `q_task`: the task pose, shape (n,), rad (n is its length); `dt`: the control
/// step T_s, s. Raises `arns.ConfigError` naming `patches.<name>.<path>` for a bad patch.
///
/// `step(contacts, q, qd, M, tau_g, t_ac=1700)` returns the joint torques τ (shape (n,),
/// N·m) to command; see its docstring.
#[pyclass(name = "Skin", module = "arns")]
#[derive(Debug, Clone)]
pub struct PySkin {
    inner: Skin,
    names: Vec<String>,
    n: usize,
    dt: f64,
    mass: DMatrix<f64>,
    bufs: [Vec<f64>; 3],
    /// This step's contacts, read.
    touches: Vec<Touch>,
    /// Their J_c (grows to the most contacts of a step; no allocation per step after).
    jacobians: Vec<DMatrix<f64>>,
}

impl PySkin {
    fn out(&self) -> &Output {
        self.inner.output()
    }

    /// The unknown-patch error of `contacts[i]`.
    fn unknown_patch(&self, i: usize, name: &str) -> PyErr {
        let known: Vec<String> = self.names.iter().map(|n| format!("{n:?}")).collect();
        StimulusError::new_err(format!(
            "contacts[{i}].patch = {name:?}: no such patch; the skin's patches are {}",
            known.join(", ")
        ))
    }

    /// Reads the contacts into `touches` and `jacobians` (nothing is stepped).
    fn read_contacts(&mut self, py: Python<'_>, contacts: &Bound<'_, PyAny>) -> PyResult<()> {
        self.touches.clear();
        let items = contacts.try_iter().map_err(|_| {
            PyTypeError::new_err(format!(
                "contacts: got {}, expected an iterable of arns.SkinContact",
                type_name(contacts)
            ))
        })?;
        for (i, item) in items.enumerate() {
            let item = item?;
            let c = item
                .cast::<PySkinContact>()
                .map_err(|_| {
                    PyTypeError::new_err(format!(
                        "contacts[{i}]: got {}, expected arns.SkinContact",
                        type_name(&item)
                    ))
                })?
                .borrow();
            let Some(patch) = self.names.iter().position(|n| *n == c.patch) else {
                return Err(self.unknown_patch(i, &c.patch));
            };
            let u_c = vector3(c.u_c.bind(py), "u_c").map_err(|e| in_contact(py, e, i, "u_c"))?;
            if self.jacobians.len() <= i {
                self.jacobians.push(DMatrix::zeros(3, self.n));
            }
            fill_matrix(&mut self.jacobians[i], c.jacobian.bind(py), "J_c")
                .map_err(|e| in_contact(py, e, i, "J_c"))?;
            self.touches.push(Touch {
                patch,
                key: c.key,
                depth_m: c.depth,
                object_radius_m: c.radius,
                u_c,
            });
        }
        Ok(())
    }

    /// {name: value} over the patches, in order.
    fn by_patch<'py, T: IntoPyObject<'py>>(
        &self,
        py: Python<'py>,
        values: impl IntoIterator<Item = T>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, v) in self.names.iter().zip(values) {
            d.set_item(name, v)?;
        }
        Ok(d)
    }
}

#[pymethods]
impl PySkin {
    #[new]
    #[pyo3(signature = (config, patches, q_task, dt))]
    fn new(
        config: &Config,
        patches: &Bound<'_, PyAny>,
        q_task: &Bound<'_, PyAny>,
        dt: f64,
    ) -> PyResult<Self> {
        let q = task_pose(q_task)?;
        let n = q.len();
        let robot = &config.cfg;
        robot
            .validate(n)
            .map_err(|e| ConfigError::new_err(e.to_string()))?;
        let robot_json = serde_json::to_value(robot)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        let items = patches.call_method0("items").map_err(|_| {
            PyTypeError::new_err(format!(
                "patches: got {}, expected a mapping of patch names to settings",
                type_name(patches)
            ))
        })?;
        let mut names = Vec::new();
        let mut specs = Vec::new();
        for item in items.try_iter()? {
            let (name, settings): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item?.extract()?;
            if !name.is_instance_of::<PyString>() {
                return Err(PyTypeError::new_err(format!(
                    "patches: a name of type {}, expected str",
                    type_name(&name)
                )));
            }
            let name: String = name.extract()?;
            if names.contains(&name) {
                return Err(ConfigError::new_err(format!(
                    "patches: {name:?} given twice (patch names are unique)"
                )));
            }
            specs.push(patch_spec(robot, &robot_json, &name, &settings, n)?);
            names.push(name);
        }
        let inner =
            Skin::new(robot, &specs, &q, dt).map_err(|e| ConfigError::new_err(e.to_string()))?;
        Ok(PySkin {
            inner,
            names,
            n,
            dt,
            mass: DMatrix::zeros(n, n),
            bufs: [Vec::new(), Vec::new(), Vec::new()],
            touches: Vec::new(),
            jacobians: Vec::new(),
        })
    }

    /// One control step; returns τ (shape (n,), N·m), a new array.
    ///
    /// - `contacts`: an iterable of `arns.SkinContact`, this step's contacts on any patches
    ///   (none: nothing touches); a key reported twice on a patch keeps its deeper report;
    /// - `q`, `qd`: joint positions (rad) and velocities (rad/s), shape (n,);
    /// - `M`: joint-space mass matrix M(q), shape (n, n), symmetric positive definite, kg·m²;
    /// - `tau_g`: gravity torque τ_G(q), shape (n,), N·m;
    /// - `t_ac`: the BioTac-like thermal sample T_AC of the robot, counts (default 1700, the
    ///   simulated sensor's baseline: no thermal stimulus).
    ///
    /// A contact naming an unknown patch raises `arns.StimulusError`, a wrong shape
    /// `ValueError`, a wrong type `TypeError`: the skin is not stepped. A non-finite or
    /// out-of-range value is a fault as in `arns-core`: `fault` holds its message, the pain
    /// class latches IV and τ is the passive τ_G − D q̇ (always finite); leave class IV with
    /// `reset()`.
    #[pyo3(signature = (contacts, q, qd, M, tau_g, t_ac = io::DEFAULT_T_AC_COUNTS))]
    #[allow(non_snake_case)]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        contacts: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        M: &Bound<'py, PyAny>,
        tau_g: &Bound<'py, PyAny>,
        t_ac: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.read_contacts(py, contacts)?;
        fill_matrix(&mut self.mass, M, "M")?;
        let n = self.n;
        let [bq, bqd, bg] = &mut self.bufs;
        let robot = RobotState {
            q: vector(q, bq, "q", n)?,
            qdot: vector(qd, bqd, "qd", n)?,
            mass: &self.mass,
            gravity_torque: vector(tau_g, bg, "tau_g", n)?,
        };
        let contacts = self
            .touches
            .iter()
            .zip(&self.jacobians)
            .map(|(t, j_c)| SkinContact {
                patch: t.patch,
                key: t.key,
                depth_m: t.depth_m,
                object_radius_m: t.object_radius_m,
                u_c: t.u_c,
                j_c,
            });
        let out = self.inner.step(contacts, t_ac, &robot);
        Ok(PyArray1::from_slice(py, out.tau.as_slice()))
    }

    /// Human reset (leaves class IV): every class back to I, adaptations back at the task,
    /// thermal normal; the slots' tissue/spiking memory (ξ, ΔR) is physical and kept.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// An independent copy, state included (a snapshot to branch from).
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __repr__(&self) -> String {
        let patches: Vec<String> = self
            .names
            .iter()
            .zip(self.inner.patches())
            .map(|(n, p)| format!("{n:?}: {} slots", p.slots().len()))
            .collect();
        format!(
            "arns.Skin(<{{{}}}, n_joints = {}, dt = {:?}>)",
            patches.join(", "),
            self.n,
            self.dt
        )
    }

    /// The patch names, in order.
    #[getter]
    fn patch_names(&self) -> Vec<String> {
        self.names.clone()
    }

    /// Contact slots of each patch: {name: max_contacts}.
    #[getter]
    fn max_contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.by_patch(py, self.inner.patches().iter().map(|p| p.slots().len()))
    }

    /// Joint count n.
    #[getter]
    fn n_joints(&self) -> usize {
        self.n
    }

    /// Control step T_s, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.dt
    }

    /// The robot's pain class 1..4 (I..IV): rises with the worst patch, returns to I only
    /// when every patch is at I, every spiking state is 0 and the controller has recovered.
    #[getter]
    fn pain(&self) -> u8 {
        self.out().pain.as_number()
    }

    /// Each patch's pain class 1..4: {name: class}.
    #[getter]
    fn patch_classes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.by_patch(py, self.out().patch_classes.iter().map(|c| c.as_number()))
    }

    /// Thermal class 1 (normal) or 2 (hot).
    #[getter]
    fn thermal(&self) -> u8 {
        self.out().thermal.as_number()
    }

    /// Contacts each patch could not feel (more than its `max_contacts` at once):
    /// {name: {"now": not felt in the latest step, "contacts": distinct contacts not felt
    /// since the start (once per unbroken run of steps unfelt), "steps": steps with any}}.
    #[getter]
    fn overflow<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, o) in self.names.iter().zip(&self.out().overflow) {
            let v = PyDict::new(py);
            v.set_item("now", o.now)?;
            v.set_item("contacts", o.contacts)?;
            v.set_item("steps", o.steps)?;
            d.set_item(name, v)?;
        }
        Ok(d)
    }

    /// Each patch's contact slots after the latest step: {name: [slot, ...]}, a slot a dict
    /// of `key` (the contact it holds, int, or None when free; a contact no longer reported
    /// keeps its slot while its spiking memory fades), `in_contact` (its contact was reported
    /// this step), `depth` (δ felt this step, m; 0 without contact) and `spikes`
    /// ([p, r, r_v, ξ], shape (4,)).
    #[getter]
    fn slots<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, p) in self.names.iter().zip(self.inner.patches()) {
            let list = PyList::empty(py);
            for s in p.slots() {
                let v = PyDict::new(py);
                v.set_item("key", s.key())?;
                v.set_item("in_contact", s.in_contact())?;
                v.set_item("depth", s.felt().depth_m)?;
                v.set_item("spikes", PyArray1::from_slice(py, s.spikes().as_array()))?;
                list.append(v)?;
            }
            d.set_item(name, list)?;
        }
        Ok(d)
    }

    /// s = [p, r, r_v, ξ] of the loudest slot of the latest step (largest p(σ), then ξ, then
    /// r): counts, counts, counts/s, 1.
    #[getter]
    fn spikes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.out().spikes.as_array())
    }

    /// p(σ) of the loudest slot, counts.
    #[getter]
    fn p(&self) -> f64 {
        self.out().spikes[Channel::P]
    }

    /// r_eff of the loudest slot (Eq. (11)), counts.
    #[getter]
    fn r_eff(&self) -> f64 {
        self.out().r_eff
    }

    /// Contacts that drove the controller in the latest step (those felt; none in class IV).
    #[getter]
    fn drives(&self) -> usize {
        self.inner.drives()
    }

    /// Desired equilibrium q_d (rad), shape (n,).
    #[getter]
    fn q_d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.out().q_d.as_slice())
    }

    /// Stiffness diagonal K_d (N·m/rad), shape (n,).
    #[getter]
    fn k_d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.out().k_d.as_slice())
    }

    /// Feed-forward torque τ_ff = τ_p + τ_comp (N·m), shape (n,).
    #[getter]
    fn tau_ff<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.out().tau_ff.as_slice())
    }

    /// Pain torque τ_p (N·m), shape (n,).
    #[getter]
    fn tau_p<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.controller().tau_p().as_slice())
    }

    /// Commanded torque τ after saturation (N·m), shape (n,): what `step` returned.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.out().tau.as_slice())
    }

    /// Joints saturated in the latest step.
    #[getter]
    fn saturated(&self) -> u32 {
        self.out().saturated
    }

    /// The input fault of the latest step (its message), or None.
    #[getter]
    fn fault(&self) -> Option<String> {
        self.out().fault.map(|f| f.to_string())
    }
}

/// Adds `SkinContact` and `Skin` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySkinContact>()?;
    m.add_class::<PySkin>()
}
