//! [`SkinSetup`]: what a run replay needs of the scenario (its `arns` section, its patches,
//! its step and its human resets), from the harness's scenario or from the resolved JSON
//! `arns show S` prints.

use std::collections::BTreeMap;
use std::path::Path;

use arns_core::config::{InterpretationConfig, SpikingConfig, TissueConfig};
use arns_core::skin::PatchSpec;
use arns_core::ArnsConfig;
use serde::Deserialize;

use super::{DEFAULT_MAX_CONTACTS, FINGERTIP};
use crate::replay::{config_error, implied_joints, validate_config, ReplayError};

/// What replaying a run needs from its scenario (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct SkinSetup {
    /// The scenario's `arns` section (the thermal channel; the default patch).
    pub arns: ArnsConfig,
    /// The patches, by name, in the run's order (`robot.patches` in name order, or the one
    /// [`FINGERTIP`]).
    pub patches: Vec<(String, PatchSpec)>,
    /// The scenario's `timestep_s`, s: the step of the run and of the perception.
    pub dt_s: f64,
    /// The `at_s` of the scenario's human reset events, s (any order).
    pub reset_at_s: Vec<f64>,
}

/// The fields of a resolved scenario that replay reads (the rest is ignored).
#[derive(Debug, Deserialize)]
struct ScenarioJson {
    #[serde(default)]
    extends: Option<serde_json::Value>,
    #[serde(default)]
    set: Option<serde_json::Value>,
    timestep_s: f64,
    robot: RobotJson,
    arns: ArnsConfig,
    #[serde(default)]
    events: Vec<EventJson>,
}

#[derive(Debug, Deserialize)]
struct RobotJson {
    #[serde(default)]
    patches: BTreeMap<String, PatchJson>,
}

#[derive(Debug, Deserialize)]
struct PatchJson {
    #[serde(default)]
    tissue: Option<TissueConfig>,
    #[serde(default)]
    spiking: Option<SpikingConfig>,
    #[serde(default)]
    interpretation: Option<InterpretationConfig>,
    #[serde(default = "default_max_contacts")]
    max_contacts: usize,
}

fn default_max_contacts() -> usize {
    DEFAULT_MAX_CONTACTS
}

#[derive(Debug, Deserialize)]
struct EventJson {
    at_s: f64,
    action: serde_json::Value,
}

impl EventJson {
    /// A human reset: `{"reset": null}` (or the bare `"reset"` serde also reads).
    fn is_reset(&self) -> bool {
        match &self.action {
            serde_json::Value::String(s) => s == "reset",
            serde_json::Value::Object(m) => m.contains_key("reset"),
            _ => false,
        }
    }
}

impl SkinSetup {
    /// The one-patch setup of a `robot.tissue_geoms` scenario: [`FINGERTIP`], one slot,
    /// `arns`'s tissue, spiking and thresholds; no resets.
    pub fn fingertip(arns: ArnsConfig, dt_s: f64) -> Self {
        let patch = PatchSpec::of(&arns, 1);
        SkinSetup {
            arns,
            patches: vec![(FINGERTIP.to_owned(), patch)],
            dt_s,
            reset_at_s: Vec::new(),
        }
    }

    /// Reads the setup from a resolved scenario's JSON (`arns show S`; `origin` names it in
    /// messages) and validates it ([`SkinSetup::validate`]).
    pub fn from_scenario_json(text: &str, origin: &str) -> Result<Self, ReplayError> {
        let value: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| config_error(origin, "", crate::json_syntax_message(&e)))?;
        Self::from_scenario_value(value, origin)
    }

    /// [`SkinSetup::from_scenario_json`] of parsed JSON.
    pub fn from_scenario_value(
        value: serde_json::Value,
        origin: &str,
    ) -> Result<Self, ReplayError> {
        let sc: ScenarioJson = serde_path_to_error::deserialize(value).map_err(|e| {
            let path = e.path().to_string();
            let path = if path == "." { String::new() } else { path };
            config_error(origin, path, e.into_inner().to_string())
        })?;
        for (field, v) in [("extends", &sc.extends), ("set", &sc.set)] {
            if v.is_some() {
                return Err(config_error(
                    origin,
                    field,
                    "not a resolved scenario: expected the JSON `arns show S` prints (bases and `set` applied)",
                ));
            }
        }
        let patches: Vec<(String, PatchSpec)> = if sc.robot.patches.is_empty() {
            vec![(FINGERTIP.to_owned(), PatchSpec::of(&sc.arns, 1))]
        } else {
            sc.robot
                .patches
                .into_iter()
                .map(|(name, p)| {
                    let spec = PatchSpec {
                        tissue: p.tissue.unwrap_or_else(|| sc.arns.tissue.clone()),
                        spiking: p.spiking.unwrap_or_else(|| sc.arns.spiking.clone()),
                        interpretation: p
                            .interpretation
                            .unwrap_or_else(|| sc.arns.interpretation.clone()),
                        max_contacts: p.max_contacts,
                    };
                    (name, spec)
                })
                .collect()
        };
        let mut reset_at_s = Vec::new();
        for (i, ev) in sc.events.iter().enumerate() {
            if ev.is_reset() {
                if !(ev.at_s.is_finite() && ev.at_s >= 0.0) {
                    return Err(config_error(
                        origin,
                        format!("events[{i}].at_s"),
                        format!("{}: expected a finite time >= 0 s", ev.at_s),
                    ));
                }
                reset_at_s.push(ev.at_s);
            }
        }
        let setup = SkinSetup {
            arns: sc.arns,
            patches,
            dt_s: sc.timestep_s,
            reset_at_s,
        };
        setup.validate(origin)?;
        Ok(setup)
    }

    /// Reads a resolved scenario file ([`SkinSetup::from_scenario_json`]).
    pub fn load_scenario(path: &Path) -> Result<Self, ReplayError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ReplayError::Read {
            file: file.clone(),
            source,
        })?;
        Self::from_scenario_json(&text, &file)
    }

    /// Checks the setup (`origin` names it in messages): the `arns` section as for replay
    /// ([`crate::replay::validate_config`]), a finite `timestep_s` > 0, at least one patch, and every
    /// patch's configuration and `max_contacts` (≥ 1).
    pub fn validate(&self, origin: &str) -> Result<(), ReplayError> {
        validate_config(&self.arns, origin).map_err(|e| match e {
            ReplayError::Config {
                file,
                path,
                message,
            } => ReplayError::Config {
                file,
                path: if path.is_empty() {
                    "arns".to_owned()
                } else {
                    format!("arns.{path}")
                },
                message,
            },
            other => other,
        })?;
        if !(self.dt_s.is_finite() && self.dt_s > 0.0) {
            return Err(config_error(
                origin,
                "timestep_s",
                format!("{}: expected a finite step > 0 s", self.dt_s),
            ));
        }
        if self.patches.is_empty() {
            return Err(config_error(origin, "robot.patches", "no patch"));
        }
        let n = implied_joints(&self.arns);
        for (name, spec) in &self.patches {
            let at = format!("robot.patches.{name}");
            if spec.max_contacts == 0 {
                return Err(config_error(
                    origin,
                    format!("{at}.max_contacts"),
                    "0: expected >= 1",
                ));
            }
            spec.config(&self.arns)
                .validate(n)
                .map_err(|e| config_error(origin, at, e.to_string()))?;
        }
        Ok(())
    }

    /// The patch names, in order.
    pub fn patch_names(&self) -> Vec<&str> {
        self.patches.iter().map(|(n, _)| n.as_str()).collect()
    }

    /// The contact slots of all patches (the sum of their `max_contacts`).
    pub fn slots(&self) -> usize {
        self.patches.iter().map(|(_, p)| p.max_contacts).sum()
    }

    /// (patch name, k) of every slot, patch by patch, slot by slot.
    pub(super) fn slot_names(&self) -> impl Iterator<Item = (&str, usize)> + '_ {
        self.patches
            .iter()
            .flat_map(|(n, p)| (0..p.max_contacts).map(move |k| (n.as_str(), k)))
    }
}
