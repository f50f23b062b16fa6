//! `arns.Contact`, `arns.Perception` and `arns.Nervous`: the nervous system stepped by the
//! caller's loop, one call per control step T_s.

use arns_core::spiking::Channel;
use arns_core::{Nervous, Output, Perception, PerceptionOutput, RobotState, SpikeState, Stimulus};
use nalgebra::{DMatrix, Vector3};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::arrays::{fill_matrix, vector, vector3};
use crate::config::Config;
use crate::errors::{value_error, ConfigError};

/// One contact stimulus on the robot's tissue in one control step (world frame, SI units).
///
/// - `depth`: penetration depth δ ≥ 0, m (0 when not in contact);
/// - `radius`: radius r_c > 0 of the touching object, m;
/// - `u_c`: unit direction of the contact force on the robot (from the object into the
///   robot), shape (3,); ignored when not in contact (None: zeros);
/// - `J_c`: translational Jacobian of the robot's contact point, shape (3, n) — rows x, y, z,
///   one column per controlled joint; not symmetric: a (n, 3) array is an error, C or
///   Fortran order (or strided) accepted; ignored when not in contact (None: zeros);
/// - `in_contact`: whether the robot is in contact (u_c and J_c meaningful); unless set, it
///   follows the depth at every step (depth > 0), so one object refilled with new depths
///   works; set it to pin it (a depth > 0 while `in_contact` is False is a fault);
/// - `t_ac`: the BioTac-like thermal sample T_AC, counts (default 1700, the simulated
///   sensor's baseline: no thermal stimulus).
///
/// Attributes are writable, so one object can be refilled every step.
#[pyclass(name = "Contact", module = "arns")]
#[derive(Debug)]
pub struct Contact {
    /// δ, m.
    #[pyo3(get, set)]
    depth: f64,
    /// r_c, m.
    #[pyo3(get, set)]
    radius: f64,
    /// u_c, (3,).
    #[pyo3(get, set)]
    u_c: Option<Py<PyAny>>,
    /// J_c, (3, n).
    #[pyo3(get, set, name = "J_c")]
    jacobian: Option<Py<PyAny>>,
    /// In contact, when given; otherwise depth > 0 at each step.
    in_contact: Option<bool>,
    /// T_AC, counts.
    #[pyo3(get, set)]
    t_ac: f64,
}

impl Contact {
    /// Whether the contact is in contact now: as set, else depth > 0.
    fn touching(&self) -> bool {
        self.in_contact.unwrap_or(self.depth > 0.0)
    }
}

#[pymethods]
impl Contact {
    /// Whether the robot is in contact: as set, else depth > 0 (evaluated now).
    #[getter]
    fn get_in_contact(&self) -> bool {
        self.touching()
    }

    /// Pin `in_contact` (None: follow the depth again).
    #[setter]
    fn set_in_contact(&mut self, v: Option<bool>) {
        self.in_contact = v;
    }

    #[new]
    #[pyo3(signature = (depth, radius, u_c = None, J_c = None, in_contact = None, t_ac = arns_io::replay::DEFAULT_T_AC_COUNTS))]
    #[allow(non_snake_case)]
    fn new(
        depth: f64,
        radius: f64,
        u_c: Option<Py<PyAny>>,
        J_c: Option<Py<PyAny>>,
        in_contact: Option<bool>,
        t_ac: f64,
    ) -> Self {
        Contact {
            depth,
            radius,
            u_c,
            jacobian: J_c,
            in_contact,
            t_ac,
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "arns.Contact(depth={:?}, radius={:?}, in_contact={}, t_ac={:?})",
            self.depth,
            self.radius,
            if self.touching() { "True" } else { "False" },
            self.t_ac
        )
    }
}

fn spikes_array<'py>(py: Python<'py>, s: &SpikeState) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, s.as_array())
}

fn fault_text(f: Option<arns_core::Fault>) -> Option<String> {
    f.map(|f| f.to_string())
}

/// Tissue → spiking → interpretation, no controller (sensor replay, a skin without an arm).
///
/// `Perception(config, dt)`: `dt` is the sample step T_s in s. `step(depth, radius, t_ac)`
/// takes one sample (δ in m, r_c in m, T_AC in counts) and returns the pain class (1..4 for
/// I..IV); the spiking state and the classes of the latest step are attributes. Without a
/// controller, the return to class I needs s = 0 only. A non-finite or out-of-range sample is
/// a fault: `fault` holds its message, the pain class latches IV (leave it with `reset()`).
#[pyclass(name = "Perception", module = "arns")]
#[derive(Debug, Clone)]
pub struct PyPerception {
    inner: Perception,
    initial: Perception,
    last: PerceptionOutput,
}

#[pymethods]
impl PyPerception {
    #[new]
    fn new(config: &Config, dt: f64) -> PyResult<Self> {
        let inner = Perception::new(&config.cfg, config.n_joints, dt)
            .map_err(|e| ConfigError::new_err(e.to_string()))?;
        Ok(PyPerception {
            initial: inner.clone(),
            inner,
            last: PerceptionOutput {
                spikes: SpikeState::ZERO,
                r_eff: 0.0,
                pain: arns_core::PainClass::I,
                thermal: arns_core::ThermalClass::Normal,
                fault: None,
            },
        })
    }

    /// One sample: δ (m), r_c (m), T_AC (counts). Returns the pain class 1..4.
    #[pyo3(signature = (depth, radius = arns_io::replay::DEFAULT_RADIUS_M, t_ac = arns_io::replay::DEFAULT_T_AC_COUNTS))]
    fn step(&mut self, depth: f64, radius: f64, t_ac: f64) -> u8 {
        self.last = self.inner.step(depth, radius, t_ac);
        self.last.pain.as_number()
    }

    /// Human reset of the pain class (IV → I) and of the thermal class; the spiking memory
    /// (ξ, ΔR) is physical and kept.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// An independent copy, state included.
    fn copy(&self) -> Self {
        self.clone()
    }

    /// A quiet perception again, as built (spiking memory cleared too).
    fn restart(&mut self) {
        self.inner = self.initial.clone();
    }

    /// s = [p, r, r_v, ξ] of the latest step (Eq. (14)): counts, counts, counts/s, 1.
    #[getter]
    fn spikes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        spikes_array(py, &self.last.spikes)
    }

    /// r_eff, the depth-type aRNs firing in the latest step (Eq. (11)), counts.
    #[getter]
    fn r_eff(&self) -> f64 {
        self.last.r_eff
    }

    /// Pain class 1..4 (I..IV).
    #[getter]
    fn pain(&self) -> u8 {
        self.last.pain.as_number()
    }

    /// Thermal class 1 (normal) or 2 (hot).
    #[getter]
    fn thermal(&self) -> u8 {
        self.last.thermal.as_number()
    }

    /// The input fault of the latest step (its message), or None.
    #[getter]
    fn fault(&self) -> Option<String> {
        fault_text(self.last.fault)
    }
}

/// The full nervous system: perception plus the pain-based impedance controller (Eq. (15)).
///
/// `Nervous(config, n_joints, dt, q_task)`: n joints, control step T_s = `dt` in s, the task
/// pose q_task (shape (n,), rad). `step(contacts, q, qd, M, tau_g)` returns the joint torques
/// τ (shape (n,), N·m) to command; see its docstring for the arguments.
#[pyclass(name = "Nervous", module = "arns")]
#[derive(Debug, Clone)]
pub struct PyNervous {
    inner: Nervous,
    n: usize,
    dt: f64,
    mass: DMatrix<f64>,
    jacobian: DMatrix<f64>,
    zero_jacobian: DMatrix<f64>,
    bufs: [Vec<f64>; 3],
}

impl PyNervous {
    fn out(&self) -> &Output {
        self.inner.output()
    }

    /// The stimulus of one contact, J_c copied into `self.jacobian`.
    fn contact_stimulus(
        &mut self,
        py: Python<'_>,
        contacts: &Bound<'_, PyAny>,
    ) -> PyResult<(f64, f64, f64, Vector3<f64>, bool)> {
        let count = contacts.len()?;
        if count == 0 {
            return Ok((
                0.0,
                arns_io::replay::DEFAULT_RADIUS_M,
                arns_io::replay::DEFAULT_T_AC_COUNTS,
                Vector3::zeros(),
                false,
            ));
        }
        if count > 1 {
            return Err(value_error(format!(
                "contacts: {count} stimuli, expected 0 or 1 (the deepest contact; one tissue patch)"
            )));
        }
        let item = contacts.get_item(0)?;
        let c = item.cast::<Contact>()?.borrow();
        let mut u_c = Vector3::zeros();
        let in_contact = c.touching();
        if in_contact {
            if let Some(u) = &c.u_c {
                u_c = vector3(u.bind(py), "contacts[0].u_c")?;
            }
            match &c.jacobian {
                Some(j) => fill_matrix(&mut self.jacobian, j.bind(py), "contacts[0].J_c")?,
                None => self.jacobian.fill(0.0),
            }
        }
        Ok((c.depth, c.radius, c.t_ac, u_c, in_contact))
    }
}

#[pymethods]
impl PyNervous {
    #[new]
    fn new(config: &Config, n_joints: usize, dt: f64, q_task: &Bound<'_, PyAny>) -> PyResult<Self> {
        let mut buf = Vec::new();
        let q = vector(q_task, &mut buf, "q_task", n_joints)?;
        let inner = Nervous::new(&config.cfg, n_joints, q, dt)
            .map_err(|e| ConfigError::new_err(e.to_string()))?;
        Ok(PyNervous {
            inner,
            n: n_joints,
            dt,
            mass: DMatrix::zeros(n_joints, n_joints),
            jacobian: DMatrix::zeros(3, n_joints),
            zero_jacobian: DMatrix::zeros(3, n_joints),
            bufs: [Vec::new(), Vec::new(), Vec::new()],
        })
    }

    /// One control step; returns τ (shape (n,), N·m), a new array.
    ///
    /// - `contacts`: a sequence of `arns.Contact`, deepest first: empty (no contact: δ = 0,
    ///   r_c = 0.1 m, T_AC = 1700) or one element (one tissue patch today);
    /// - `q`, `qd`: joint positions (rad) and velocities (rad/s), shape (n,);
    /// - `M`: joint-space mass matrix M(q), shape (n, n), symmetric positive definite, kg·m²;
    /// - `tau_g`: gravity torque τ_G(q), shape (n,), N·m.
    ///
    /// Float64 arrays are read in place when contiguous; any order of M and J_c is accepted.
    /// Wrong shapes raise ValueError. A non-finite or out-of-range value is a fault as in
    /// `arns-core`: `fault` holds its message, the pain class latches IV and τ is the passive
    /// τ_G − D q̇ (always finite); leave class IV with `reset()`.
    #[pyo3(signature = (contacts, q, qd, M, tau_g))]
    #[allow(non_snake_case)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        contacts: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        M: &Bound<'py, PyAny>,
        tau_g: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (depth_m, object_radius_m, t_ac_counts, u_c, in_contact) =
            self.contact_stimulus(py, contacts)?;
        fill_matrix(&mut self.mass, M, "M")?;
        let n = self.n;
        let [bq, bqd, bg] = &mut self.bufs;
        let robot = RobotState {
            q: vector(q, bq, "q", n)?,
            qdot: vector(qd, bqd, "qd", n)?,
            mass: &self.mass,
            gravity_torque: vector(tau_g, bg, "tau_g", n)?,
        };
        let stim = Stimulus {
            depth_m,
            object_radius_m,
            t_ac_counts,
            u_c,
            contact_jacobian: if in_contact {
                &self.jacobian
            } else {
                &self.zero_jacobian
            },
            in_contact,
        };
        let out = self.inner.step(&stim, &robot);
        Ok(PyArray1::from_slice(py, out.tau.as_slice()))
    }

    /// Human reset (leaves class IV): class I, adaptations back at the task, thermal normal;
    /// the tissue/spiking memory (ξ, ΔR) is physical and kept.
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

    /// s = [p, r, r_v, ξ] of the latest step (Eq. (14)): counts, counts, counts/s, 1.
    #[getter]
    fn spikes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        spikes_array(py, &self.out().spikes)
    }

    /// p(σ) of the latest step, counts.
    #[getter]
    fn p(&self) -> f64 {
        self.out().spikes[Channel::P]
    }

    /// r(δ) of the latest step, counts.
    #[getter]
    fn r(&self) -> f64 {
        self.out().spikes[Channel::R]
    }

    /// r_v of the latest step, counts/s.
    #[getter]
    fn r_v(&self) -> f64 {
        self.out().spikes[Channel::Rv]
    }

    /// ξ of the latest step.
    #[getter]
    fn xi(&self) -> f64 {
        self.out().spikes[Channel::Xi]
    }

    /// r_eff of the latest step (Eq. (11)), counts.
    #[getter]
    fn r_eff(&self) -> f64 {
        self.out().r_eff
    }

    /// Pain class 1..4 (I..IV).
    #[getter]
    fn pain(&self) -> u8 {
        self.out().pain.as_number()
    }

    /// Thermal class 1 (normal) or 2 (hot).
    #[getter]
    fn thermal(&self) -> u8 {
        self.out().thermal.as_number()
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
        fault_text(self.out().fault)
    }
}
