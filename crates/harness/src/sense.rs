//! Sensing: MuJoCo's contact solver → the aRNS's contact quantities.
//!
//! After `mj_step1` (collision detection done, positions current) we read, for the contacts
//! that involve a tissue geom:
//! - **depth** δ = max(0, −dist) of the *deepest* tissue contact (aggregation rule: the
//!   deepest contact defines δ, the contact point, u_c, J_c and the object radius r_c; the
//!   normal forces of all tissue contacts are summed);
//! - **u_c**, the unit direction of the contact force on the robot (MuJoCo's contact normal
//!   points from geom1 to geom2 and the force acts on geom2 along it, so u_c = +n when the
//!   tissue is geom2 and −n when it is geom1);
//! - **J_c**, the 3×n translational Jacobian of the tissue body at the contact point, restricted
//!   to the robot's joints;
//! - M(q) (n×n block of `mj_fullM`) and τ_G(q) (the gravity-only bias, q̇ = 0, from the
//!   step's own `cinert`/`cdof`: [`Data::gravity_torque_after_step1`]).
//!
//! After `mj_step2` the constraint forces of the same contacts are valid: the **normal force**
//! F_n (sum over tissue contacts) and the **stress**, the mean Hertz pressure
//! σ = F_n / (π a²). The contact radius comes from the solver's force through Hertz's law,
//! a = (3 F_n R / (4 E*))^{1/3}, with R = r_t r_c / (r_t + r_c) (r_t the tissue geom's radius,
//! r_c the object's) and E* the tissue/object effective modulus of the aRNS tissue
//! configuration. (Deriving a from the depth instead, a = √(R δ), divides by δ → 0 at the
//! first and last step of every contact, where MuJoCo's soft contact already carries force.)

use mujoco::{Data, GeomType, GravityWorkspace, Model, ObjType};
use nalgebra::{DMatrix, Vector3};

use crate::scenario::{resolve_name, ScenarioError};

/// The contact quantities of one step.
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactSample {
    /// Whether any tissue contact with penetration exists.
    pub in_contact: bool,
    /// Penetration depth of the deepest tissue contact, m.
    pub depth_m: f64,
    /// Contact point, world frame, m.
    pub point_in_world: [f64; 3],
    /// Unit direction of the contact force on the robot, world frame.
    pub u_c: [f64; 3],
    /// Radius r_c of the touching object, m.
    pub object_radius_m: f64,
    /// Effective Hertz radius of the pair R, m.
    pub hertz_radius_m: f64,
    /// Body of the touching object.
    pub object_body: usize,
}

/// Tissue sensor bound to one model.
#[derive(Debug)]
pub struct TissueSensor {
    is_tissue: Vec<bool>,
    geom_radius_m: Vec<Option<f64>>,
    default_object_radius_m: f64,
    dofs: Vec<usize>,
    nv: usize,
    jacp: Vec<f64>,
    full_m: Vec<f64>,
    full_g: Vec<f64>,
    gravity_ws: GravityWorkspace,
    /// J_c, 3×n.
    pub jacobian: DMatrix<f64>,
    /// M(q), n×n.
    pub mass: DMatrix<f64>,
    /// τ_G(q), n.
    pub gravity: Vec<f64>,
}

fn natural_radius(model: &Model, g: usize) -> Option<f64> {
    let size = model.geom_size(g);
    match model.geom_type(g) {
        GeomType::Sphere | GeomType::Capsule | GeomType::Cylinder => Some(size[0]),
        GeomType::Ellipsoid => Some(size[0].min(size[1]).min(size[2])),
        _ => None,
    }
}

impl TissueSensor {
    /// Bind to `model`: `tissue` geom names, the robot's dof addresses in controller order.
    pub fn new(
        model: &std::sync::Arc<Model>,
        tissue: &[String],
        dofs: Vec<usize>,
        default_object_radius_m: f64,
        file: &str,
    ) -> Result<Self, ScenarioError> {
        let ngeom = model.ngeom();
        let mut is_tissue = vec![false; ngeom];
        for (i, name) in tissue.iter().enumerate() {
            let g = resolve_name(
                model,
                ObjType::Geom,
                name,
                file,
                format!("robot.tissue_geoms[{i}]"),
            )?;
            is_tissue[g] = true;
        }
        let geom_radius_m = (0..ngeom).map(|g| natural_radius(model, g)).collect();
        let nv = model.nv();
        let n = dofs.len();
        Ok(Self {
            is_tissue,
            geom_radius_m,
            default_object_radius_m,
            dofs,
            nv,
            jacp: vec![0.0; 3 * nv],
            full_m: vec![0.0; nv * nv],
            full_g: vec![0.0; nv],
            gravity_ws: GravityWorkspace::new(model),
            jacobian: DMatrix::zeros(3, n),
            mass: DMatrix::zeros(n, n),
            gravity: vec![0.0; n],
        })
    }

    /// Read contacts, J_c, M and τ_G after `mj_step1`.
    pub fn sample(&mut self, data: &Data) -> Result<ContactSample, mujoco::Error> {
        let mut best: Option<(usize, f64)> = None;
        for (i, c) in data.contacts().enumerate() {
            if !(self.is_tissue[c.geom1] || self.is_tissue[c.geom2]) {
                continue;
            }
            let d = c.depth_m();
            if d > 0.0 && best.is_none_or(|(_, bd)| d > bd) {
                best = Some((i, d));
            }
        }

        // M(q) and τ_G(q) on the robot's dofs.
        data.full_mass_matrix(&mut self.full_m);
        // Called right after mj_step1: τ_G from its cinert/cdof (bit-identical to the full
        // recomputation, no scratch mjData).
        data.gravity_torque_after_step1(&mut self.gravity_ws, &mut self.full_g)?;
        let n = self.dofs.len();
        let mass = self.mass.as_mut_slice();
        for (r, &dr) in self.dofs.iter().enumerate() {
            self.gravity[r] = self.full_g[dr];
            let row = &self.full_m[dr * self.nv..(dr + 1) * self.nv];
            // Column-major: element (r, c) at c·n + r.
            for (c, &dc) in self.dofs.iter().enumerate() {
                mass[c * n + r] = row[dc];
            }
        }

        let Some((i, depth)) = best else {
            self.jacobian.fill(0.0);
            return Ok(ContactSample {
                object_radius_m: self.default_object_radius_m,
                ..Default::default()
            });
        };
        let c = data.contact(i);
        let n = c.normal();
        let (tissue_geom, object_geom, sign) = if self.is_tissue[c.geom2] {
            (c.geom2, c.geom1, 1.0)
        } else {
            (c.geom1, c.geom2, -1.0)
        };
        let model = data.model();
        let tissue_body = model.geom_body(tissue_geom);
        data.jac(tissue_body, c.pos, &mut self.jacp, None);
        for r in 0..3 {
            for (col, &d) in self.dofs.iter().enumerate() {
                self.jacobian[(r, col)] = self.jacp[r * self.nv + d];
            }
        }
        let r_c = self.geom_radius_m[object_geom].unwrap_or(self.default_object_radius_m);
        let r_t = self.geom_radius_m[tissue_geom].unwrap_or(r_c);
        Ok(ContactSample {
            in_contact: true,
            depth_m: depth,
            point_in_world: c.pos,
            u_c: [sign * n[0], sign * n[1], sign * n[2]],
            object_radius_m: r_c,
            hertz_radius_m: r_t * r_c / (r_t + r_c),
            object_body: model.geom_body(object_geom),
        })
    }

    /// After `mj_step2`: total normal force on the tissue (N), mean Hertz stress of the
    /// deepest contact (Pa) and the force on the robot at the deepest contact (world, N).
    ///
    /// `effective_modulus_pa` is E* of the tissue/object pair.
    pub fn forces(
        &self,
        data: &Data,
        sample: &ContactSample,
        effective_modulus_pa: f64,
    ) -> (f64, f64, [f64; 3]) {
        if !sample.in_contact {
            return (0.0, 0.0, [0.0; 3]);
        }
        let mut total = 0.0;
        for (i, c) in data.contacts().enumerate() {
            if (self.is_tissue[c.geom1] || self.is_tissue[c.geom2]) && c.depth_m() > 0.0 {
                total += data.contact_force(i)[0].max(0.0);
            }
        }
        let stress = if total > 0.0 {
            // Hertz: a³ = 3 F R / (4 E*); mean pressure σ = F / (π a²).
            let a = (3.0 * total * sample.hertz_radius_m / (4.0 * effective_modulus_pa)).cbrt();
            total / (std::f64::consts::PI * a * a)
        } else {
            0.0
        };
        let u = Vector3::from(sample.u_c);
        let f = u * total;
        (total, stress, [f.x, f.y, f.z])
    }
}
