//! A scenario bound to its model: every name resolved, every value validated, before a
//! [`Simulation`](crate::simulation::Simulation) starts (so a misspelt name is bad input,
//! exit 2, not a failure at t = 0).

use std::sync::Arc;

use mujoco::{Model, ObjType};

use crate::catalog::{Catalog, Loaded};
use crate::scenario::{resolve_name, Scenario, ScenarioError};
use crate::script::Script;
use crate::sense::TissueSensor;

/// A scenario bound to its loaded model, everything name-resolved and validated.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub scenario: Scenario,
    pub origin_name: String,
    pub model: Arc<Model>,
    pub joint_names: Vec<String>,
    pub(crate) qpos_adr: Vec<usize>,
    pub(crate) dof_adr: Vec<usize>,
    pub(crate) actuator_ids: Vec<usize>,
    pub(crate) keyframe: Option<usize>,
    pub(crate) q_task: Vec<f64>,
    /// The geom ids of each tissue patch (`robot.patches` order; one for the fingertip).
    pub(crate) patch_geoms: Vec<Vec<usize>>,
}

/// Failure to prepare a run: bad input (exit 2).
#[derive(Debug, thiserror::Error)]
pub enum PrepareError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

impl Prepared {
    /// Load the model and resolve the scenario against it.
    pub fn new(catalog: &Catalog, loaded: Loaded) -> Result<Self, PrepareError> {
        let file = loaded.origin.display_name();
        let path = catalog.resolve_model(&loaded)?;
        let mut model = Model::from_xml_file(&path).map_err(|e| {
            ScenarioError::new(
                &file,
                "model",
                // One line: MuJoCo's XML errors span several (error code, line number).
                format!(
                    "MuJoCo cannot load {}: {}",
                    path.display(),
                    e.to_string().trim().replace('\n', " ")
                ),
            )
        })?;
        let sc = loaded.scenario;
        model.set_timestep(sc.timestep_s);
        let model = Arc::new(model);
        let r = &sc.robot;
        let n = r.joints.len();
        let mut qpos_adr = Vec::with_capacity(n);
        let mut dof_adr = Vec::with_capacity(n);
        let mut actuator_ids = Vec::with_capacity(n);
        for (i, name) in r.joints.iter().enumerate() {
            let j = resolve_name(
                &model,
                ObjType::Joint,
                name,
                &file,
                format!("robot.joints[{i}]"),
            )?;
            qpos_adr.push(model.jnt_qposadr(j));
            dof_adr.push(model.jnt_dofadr(j));
        }
        for (i, name) in r.actuators.iter().enumerate() {
            let a = resolve_name(
                &model,
                ObjType::Actuator,
                name,
                &file,
                format!("robot.actuators[{i}]"),
            )?;
            actuator_ids.push(a);
        }
        let keyframe = match &r.keyframe {
            Some(k) => Some(resolve_name(
                &model,
                ObjType::Key,
                k,
                &file,
                "robot.keyframe",
            )?),
            None => None,
        };
        let q_task = match keyframe {
            Some(k) => qpos_adr.iter().map(|&a| model.key_qpos(k)[a]).collect(),
            None => vec![0.0; n],
        };
        // Resolve the event and tissue names now, so that a misspelt body, joint or geom is
        // bad input (exit 2, before any output file exists), not a failure at t = 0.
        Script::new(&sc, &model, &file)?;
        let sensor = if r.patches.is_empty() {
            TissueSensor::new(
                &model,
                &r.tissue_geoms,
                dof_adr.clone(),
                r.default_object_radius_m,
                &file,
            )?
        } else {
            let patches: Vec<_> = r.patches.iter().collect();
            TissueSensor::with_patches(
                &model,
                &patches,
                &sc.arns,
                dof_adr.clone(),
                r.default_object_radius_m,
                &file,
            )?
        };
        Ok(Self {
            patch_geoms: sensor.patch_geoms(),
            joint_names: r.joints.clone(),
            scenario: sc,
            origin_name: file,
            model,
            qpos_adr,
            dof_adr,
            actuator_ids,
            keyframe,
            q_task,
        })
    }

    /// Load a scenario file or embedded scenario name (as `arns run` takes it) and prepare
    /// it.
    pub fn load(catalog: &Catalog, arg: &str) -> Result<Self, PrepareError> {
        Self::new(catalog, catalog.load_scenario(arg)?)
    }

    /// Parse a scenario from JSON text (models resolve as embedded names or absolute paths)
    /// and prepare it.
    pub fn from_json(catalog: &Catalog, json: &str) -> Result<Self, PrepareError> {
        Self::new(catalog, catalog.load_scenario_json(json)?)
    }

    /// The MuJoCo geom ids of each tissue patch, in `robot.patches` (name) order; with
    /// `robot.tissue_geoms` the one entry is the fingertip's geoms.
    pub fn patch_geoms(&self) -> &[Vec<usize>] {
        &self.patch_geoms
    }

    /// The resolved tissue patches, one line each: name, pool size, E* and each geom (its
    /// name or `#id`, body, MuJoCo type and Hertz radius). With `robot.tissue_geoms` the one
    /// patch is `fingertip`.
    pub fn patch_listing(&self) -> Vec<String> {
        let sc = &self.scenario;
        let m = &self.model;
        let name_of = |t: ObjType, id: usize| {
            m.id_to_name(t, id)
                .map_or_else(|| format!("#{id}"), str::to_owned)
        };
        // The fingertip form aggregates its contacts into one stimulus.
        let patches: Vec<(&str, arns_core::config::TissueConfig, usize)> =
            if sc.robot.patches.is_empty() {
                vec![("fingertip", sc.arns.tissue.clone(), 1)]
            } else {
                sc.robot
                    .patches
                    .iter()
                    .map(|(n, p)| (n.as_str(), p.spec(&sc.arns).tissue, p.max_contacts))
                    .collect()
            };
        patches
            .iter()
            .zip(&self.patch_geoms)
            .map(|((name, tissue, max_contacts), geoms)| {
                let e_star = arns_core::tissue::Tissue::new(tissue).effective_modulus_pa();
                let list: Vec<String> = geoms
                    .iter()
                    .map(|&g| {
                        let radius = crate::sense::hertz_radius_of(m, g).map_or_else(
                            || "no radius".to_owned(),
                            |r| format!("r {:.1} mm", r * 1e3),
                        );
                        format!(
                            "{} (body {}, group {}, {:?}, {radius})",
                            name_of(ObjType::Geom, g),
                            name_of(ObjType::Body, m.geom_body(g)),
                            m.geom_group(g),
                            m.geom_type(g),
                        )
                    })
                    .collect();
                format!(
                    "patch {name}: {} geom{}: {}; E* {:.1} kPa; up to {} contacts",
                    geoms.len(),
                    if geoms.len() == 1 { "" } else { "s" },
                    list.join(", "),
                    e_star * 1e-3,
                    max_contacts
                )
            })
            .collect()
    }

    /// Number of controlled joints.
    pub fn n_joints(&self) -> usize {
        self.qpos_adr.len()
    }

    /// The task pose q_task (the keyframe's joint positions, else zeros), controller order.
    pub fn q_task(&self) -> &[f64] {
        &self.q_task
    }
}
