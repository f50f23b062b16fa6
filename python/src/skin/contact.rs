//! `arns.SkinContact`: one contact on a named patch in one step.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt};

use super::setup::type_name;
use crate::errors::value_error;

/// One contact on a named patch of an `arns.Skin` in one control step (world frame, SI
/// units).
///
/// - `patch`: the name of the patch it touches (a key of the skin's `patches`);
/// - `key`: the contact's identity while it lasts, an int in [0, 2**64) (e.g. the touching
///   geom's id): a contact keeps its slot, and so its spiking memory, while its key is
///   reported on the same patch;
/// - `depth`: penetration depth δ ≥ 0, m;
/// - `radius`: radius r_c > 0 of the touching object, m;
/// - `u_c`: unit direction of the contact force on the robot (from the object into the
///   robot), shape (3,);
/// - `J_c`: translational Jacobian of the robot's contact point, shape (3, n) — rows x, y, z,
///   one column per controlled joint; a (n, 3) array is an error; any memory order.
///
/// A reported contact is in contact (there is no `in_contact`: leave a contact out of the
/// step when it ends). Attributes are writable, so one object can be refilled every step.
#[pyclass(name = "SkinContact", module = "arns")]
#[derive(Debug)]
pub struct PySkinContact {
    /// The patch's name.
    #[pyo3(get, set)]
    pub(super) patch: String,
    pub(super) key: u64,
    /// δ, m.
    #[pyo3(get, set)]
    pub(super) depth: f64,
    /// r_c, m.
    #[pyo3(get, set)]
    pub(super) radius: f64,
    /// u_c, (3,).
    #[pyo3(get, set)]
    pub(super) u_c: Py<PyAny>,
    /// J_c, (3, n).
    #[pyo3(get, set, name = "J_c")]
    pub(super) jacobian: Py<PyAny>,
}

/// A contact key: an int in [0, 2**64).
fn contact_key(key: &Bound<'_, PyAny>) -> PyResult<u64> {
    if key.is_instance_of::<PyBool>() || !key.is_instance_of::<PyInt>() {
        return Err(PyTypeError::new_err(format!(
            "SkinContact.key: got {}, expected an int in [0, 2**64)",
            type_name(key)
        )));
    }
    key.extract::<u64>().map_err(|_| {
        value_error(format!(
            "SkinContact.key = {}: expected an int in [0, 2**64)",
            key.repr().map_or_else(|_| "?".into(), |r| r.to_string())
        ))
    })
}

#[pymethods]
impl PySkinContact {
    #[new]
    #[pyo3(signature = (patch, key, depth, radius, u_c, J_c))]
    #[allow(non_snake_case)]
    fn new(
        patch: String,
        key: &Bound<'_, PyAny>,
        depth: f64,
        radius: f64,
        u_c: Py<PyAny>,
        J_c: Py<PyAny>,
    ) -> PyResult<Self> {
        Ok(PySkinContact {
            patch,
            key: contact_key(key)?,
            depth,
            radius,
            u_c,
            jacobian: J_c,
        })
    }

    /// The contact's identity while it lasts, an int in [0, 2**64).
    #[getter]
    fn key(&self) -> u64 {
        self.key
    }

    #[setter]
    fn set_key(&mut self, key: &Bound<'_, PyAny>) -> PyResult<()> {
        self.key = contact_key(key)?;
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "arns.SkinContact(patch={:?}, key={}, depth={:?}, radius={:?})",
            self.patch, self.key, self.depth, self.radius
        )
    }
}
