//! Helpers shared by the arns-core integration tests.

use arns_core::Stimulus;
use nalgebra::{DMatrix, Vector3};

/// No contact: δ = 0, T_AC = 0, object radius 0.1 m, with the given (unused) Jacobian.
pub fn no_contact(jc: &DMatrix<f64>) -> Stimulus<'_> {
    Stimulus {
        depth_m: 0.0,
        object_radius_m: 0.1,
        t_ac_counts: 0.0,
        u_c: Vector3::zeros(),
        contact_jacobian: jc,
        in_contact: false,
    }
}
