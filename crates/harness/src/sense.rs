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

use crate::controller::ContactStimulus;
use crate::record::{PatchReading, SkinContactViz};
use crate::scenario::{resolve_name, PatchDef, ScenarioError};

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

/// Mean Hertz pressure σ = F / (π a²) with a³ = 3 F R / (4 E*); 0 without force.
fn hertz_stress(force_n: f64, hertz_radius_m: f64, modulus_pa: f64) -> f64 {
    if force_n > 0.0 {
        let a = (3.0 * force_n * hertz_radius_m / (4.0 * modulus_pa)).cbrt();
        force_n / (std::f64::consts::PI * a * a)
    } else {
        0.0
    }
}

/// Tissue sensor bound to one model.
#[derive(Debug)]
pub struct TissueSensor {
    /// Per geom: the skin patch it belongs to (`robot.patches` order; 0 for the fingertip of
    /// `robot.tissue_geoms`), if it is tissue at all.
    patch_of: Vec<Option<usize>>,
    /// Per entry of [`TissueSensor::sample_patches`]'s list: the MuJoCo contact that defines
    /// it (its deepest point), allocated with the list.
    patch_contact: Vec<usize>,
    /// E* of each patch's tissue against its object, Pa.
    patch_modulus_pa: Vec<f64>,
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

/// The radius the Hertz law takes for geom `g`: spheres, capsules and cylinders their radius,
/// ellipsoids their smallest semi-axis, m; other shapes have none.
pub fn hertz_radius_of(model: &Model, g: usize) -> Option<f64> {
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
        let mut patch_of = vec![None; ngeom];
        for (i, name) in tissue.iter().enumerate() {
            let g = resolve_name(
                model,
                ObjType::Geom,
                name,
                file,
                format!("robot.tissue_geoms[{i}]"),
            )?;
            patch_of[g] = Some(0);
        }
        Self::build(model, patch_of, dofs, default_object_radius_m)
    }

    /// Bind to `model` with the skin patches of `robot.patches` (in their map order): each
    /// patch's geoms by name and by body + group. Refused (with the JSON path): an unknown
    /// geom or body, a patch that selects no geom, a geom in two patches, and a patch geom
    /// with no radius for the Hertz law (spheres, capsules, cylinders and ellipsoids have
    /// one). `arns` gives the tissue of a patch without its own (for its Hertz stress).
    pub fn with_patches(
        model: &std::sync::Arc<Model>,
        patches: &[(&String, &PatchDef)],
        arns: &arns_core::ArnsConfig,
        dofs: Vec<usize>,
        default_object_radius_m: f64,
        file: &str,
    ) -> Result<Self, ScenarioError> {
        let ngeom = model.ngeom();
        let mut patch_of: Vec<Option<usize>> = vec![None; ngeom];
        for (pi, (name, p)) in patches.iter().enumerate() {
            let at = |field: String| format!("robot.patches.{name}.{field}");
            let mut claim = |g: usize, path: String| -> Result<(), ScenarioError> {
                match patch_of[g] {
                    Some(other) if other != pi => Err(ScenarioError::new(
                        file,
                        path,
                        format!(
                            "geom {} is already in patch \"{}\" (patches may not overlap)",
                            model
                                .id_to_name(ObjType::Geom, g)
                                .map_or_else(|| format!("#{g}"), str::to_owned),
                            patches[other].0
                        ),
                    )),
                    _ => {
                        if hertz_radius_of(model, g).is_none() {
                            return Err(ScenarioError::new(
                                file,
                                path,
                                format!(
                                    "geom {} has no radius for the Hertz law (a {:?}): use a sphere, capsule, cylinder or ellipsoid",
                                    model.id_to_name(ObjType::Geom, g).map_or_else(|| format!("#{g}"), str::to_owned),
                                    model.geom_type(g)
                                ),
                            ));
                        }
                        patch_of[g] = Some(pi);
                        Ok(())
                    }
                }
            };
            for (i, geom) in p.geoms.iter().enumerate() {
                let path = at(format!("geoms[{i}]"));
                let g = resolve_name(model, ObjType::Geom, geom, file, path.clone())?;
                claim(g, path)?;
            }
            for (i, body) in p.bodies.iter().enumerate() {
                let path = at(format!("bodies[{i}]"));
                let b = resolve_name(model, ObjType::Body, body, file, path.clone())?;
                let group = p.group.unwrap_or(0);
                let mut found = false;
                for g in
                    (0..ngeom).filter(|&g| model.geom_body(g) == b && model.geom_group(g) == group)
                {
                    claim(g, path.clone())?;
                    found = true;
                }
                if !found {
                    return Err(ScenarioError::new(
                        file,
                        path,
                        format!("body {body} has no geom in group {group}"),
                    ));
                }
            }
        }
        let mut sensor = Self::build(model, patch_of, dofs, default_object_radius_m)?;
        // One entry per contact the skin can feel at once, as the simulation's list.
        let pool = patches.iter().map(|(_, p)| p.max_contacts).sum();
        sensor.patch_contact = vec![0; pool];
        sensor.patch_modulus_pa = patches
            .iter()
            .map(|(_, p)| {
                arns_core::tissue::Tissue::new(&p.spec(arns).tissue).effective_modulus_pa()
            })
            .collect();
        Ok(sensor)
    }

    fn build(
        model: &std::sync::Arc<Model>,
        patch_of: Vec<Option<usize>>,
        dofs: Vec<usize>,
        default_object_radius_m: f64,
    ) -> Result<Self, ScenarioError> {
        let ngeom = model.ngeom();
        let geom_radius_m = (0..ngeom).map(|g| hertz_radius_of(model, g)).collect();
        let nv = model.nv();
        let n = dofs.len();
        Ok(Self {
            patch_of,
            patch_contact: Vec::new(),
            patch_modulus_pa: Vec::new(),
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

    fn is_tissue(&self, geom: usize) -> bool {
        self.patch_of[geom].is_some()
    }

    /// The geoms of each patch, by patch id (the fingertip's for `robot.tissue_geoms`).
    pub fn patch_geoms(&self) -> Vec<Vec<usize>> {
        let n = self.patch_of.iter().flatten().max().map_or(0, |&p| p + 1);
        let mut out = vec![Vec::new(); n];
        for (g, p) in self.patch_of.iter().enumerate() {
            if let Some(p) = p {
                out[*p].push(g);
            }
        }
        out
    }

    /// Read contacts, J_c, M and τ_G after `mj_step1`.
    pub fn sample(&mut self, data: &Data) -> Result<ContactSample, mujoco::Error> {
        let mut best: Option<(usize, f64)> = None;
        for (i, c) in data.contacts().enumerate() {
            if !(self.is_tissue(c.geom1) || self.is_tissue(c.geom2)) {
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
        let (tissue_geom, object_geom, sign) = if self.is_tissue(c.geom2) {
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

    /// After `mj_step1` and [`TissueSensor::sample`]: the skin's contacts, one per (patch,
    /// touching body) pair, into `out[..n]` (entries reused, grown only when a step has more
    /// pairs than ever before); returns n. Several MuJoCo contact points between a patch and
    /// one body are one contact: the deepest point gives δ, the point, u_c, J_c and r_c
    /// (as the single-patch aggregation), so a contact split into coincident halves is felt
    /// once. Sorted deepest first. A contact that was there in the previous step (same patch
    /// and body) gets δ̇ from its previous depth and the force and stress
    /// [`TissueSensor::patch_forces`] measured then (`previous`); a new one δ̇ = δ/T_s
    /// (`dt_s`) and no force yet, as the fingertip's stimulus.
    pub fn sample_patches(
        &mut self,
        data: &Data,
        out: &mut Vec<ContactStimulus>,
        previous: &[SkinContactViz],
        dt_s: f64,
    ) -> usize {
        let model = data.model();
        let mut n = 0;
        for (i, c) in data.contacts().enumerate() {
            let d = c.depth_m();
            if d <= 0.0 {
                continue;
            }
            let (tissue_geom, object_geom) = match (self.patch_of[c.geom1], self.patch_of[c.geom2])
            {
                (_, Some(_)) => (c.geom2, c.geom1),
                (Some(_), None) => (c.geom1, c.geom2),
                (None, None) => continue,
            };
            let Some(patch) = self.patch_of[tissue_geom] else {
                continue;
            };
            let body = model.geom_body(object_geom);
            let slot = out[..n]
                .iter()
                .position(|e| e.patch == patch && e.object_body == body);
            let e = match slot {
                Some(j) if out[j].depth_m >= d => continue,
                Some(j) => j,
                None => {
                    if n == out.len() {
                        out.push(ContactStimulus::new(patch, self.dofs.len()));
                    }
                    if n == self.patch_contact.len() {
                        self.patch_contact.push(0);
                    }
                    n += 1;
                    n - 1
                }
            };
            self.patch_contact[e] = i;
            let nrm = c.normal();
            let sign = if tissue_geom == c.geom2 { 1.0 } else { -1.0 };
            let r_c = self.geom_radius_m[object_geom].unwrap_or(self.default_object_radius_m);
            let entry = &mut out[e];
            entry.patch = patch;
            entry.object_body = body;
            entry.depth_m = d;
            entry.point_in_world = c.pos;
            entry.normal = [sign * nrm[0], sign * nrm[1], sign * nrm[2]];
            entry.object_radius_m = r_c;
        }
        for (k, entry) in out[..n].iter_mut().enumerate() {
            let c = data.contact(self.patch_contact[k]);
            let tissue_geom = if self.patch_of[c.geom2].is_some() {
                c.geom2
            } else {
                c.geom1
            };
            let r_c = entry.object_radius_m;
            let r_t = self.geom_radius_m[tissue_geom].unwrap_or(r_c);
            entry.hertz_radius_m = r_t * r_c / (r_t + r_c);
            let before = previous
                .iter()
                .find(|p| p.patch == entry.patch && p.object_body == entry.object_body)
                .copied()
                .unwrap_or_default();
            entry.depth_rate_m_per_s = (entry.depth_m - before.depth_m) / dt_s;
            entry.force_n = before.force_n;
            entry.stress_pa = before.stress_pa;
            data.jac(model.geom_body(tissue_geom), c.pos, &mut self.jacp, None);
            for r in 0..3 {
                for (col, &dof) in self.dofs.iter().enumerate() {
                    entry.jacobian[(r, col)] = self.jacp[r * self.nv + dof];
                }
            }
        }
        out[..n].sort_by(|a, b| b.depth_m.total_cmp(&a.depth_m));
        n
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
            if (self.is_tissue(c.geom1) || self.is_tissue(c.geom2)) && c.depth_m() > 0.0 {
                total += data.contact_force(i)[0].max(0.0);
            }
        }
        let stress = hertz_stress(total, sample.hertz_radius_m, effective_modulus_pa);
        let u = Vector3::from(sample.u_c);
        let f = u * total;
        (total, stress, [f.x, f.y, f.z])
    }

    /// After `mj_step2` and [`TissueSensor::sample_patches`] (`contacts`, this step's):
    /// each contact's normal force (the sum over its MuJoCo points), its force on the robot
    /// and its Hertz stress (its own force and R, its patch's E*) into `viz`; each patch's
    /// [`PatchReading`] into `patches`. `viz` is the next step's `previous`.
    pub fn patch_forces(
        &self,
        data: &Data,
        contacts: &[ContactStimulus],
        viz: &mut [SkinContactViz],
        patches: &mut [PatchReading],
    ) {
        let model = data.model();
        for (v, c) in viz.iter_mut().zip(contacts) {
            *v = SkinContactViz {
                patch: c.patch,
                object_body: c.object_body,
                depth_m: c.depth_m,
                force_n: 0.0,
                stress_pa: 0.0,
                point_in_world: c.point_in_world,
                force_in_world: [0.0; 3],
            };
        }
        for (i, c) in data.contacts().enumerate() {
            if c.depth_m() <= 0.0 {
                continue;
            }
            let (tissue_geom, object_geom) = match (self.patch_of[c.geom1], self.patch_of[c.geom2])
            {
                (_, Some(_)) => (c.geom2, c.geom1),
                (Some(_), None) => (c.geom1, c.geom2),
                (None, None) => continue,
            };
            let (patch, body) = (self.patch_of[tissue_geom], model.geom_body(object_geom));
            let found = contacts
                .iter()
                .position(|s| Some(s.patch) == patch && s.object_body == body);
            if let Some(j) = found.filter(|&j| j < viz.len()) {
                viz[j].force_n += data.contact_force(i)[0].max(0.0);
            }
        }
        patches.fill(PatchReading::default());
        for (v, c) in viz.iter_mut().zip(contacts) {
            v.force_in_world = c.normal.map(|u| u * v.force_n);
            let modulus = self
                .patch_modulus_pa
                .get(c.patch)
                .copied()
                .unwrap_or(f64::NAN);
            v.stress_pa = hertz_stress(v.force_n, c.hertz_radius_m, modulus);
            if let Some(p) = patches.get_mut(c.patch) {
                p.depth_m = p.depth_m.max(c.depth_m);
                p.force_n += v.force_n;
                p.stress_pa = p.stress_pa.max(v.stress_pa);
            }
        }
    }
}
