//! Replay of a whole-arm skin: one stimulus per tissue patch (`depth_m.<patch>`,
//! `radius_m.<patch>` columns) through the skin perception of the simulation
//! ([`arns_core::skin::SkinPerception`]: each patch with its own tissue, spiking model,
//! thresholds and class, the robot class across patches by the reflex-graph rules of
//! [`arns_core::interpretation::ReflexGraph`], the thermal class).
//!
//! # Input
//! `t` and `t_ac` as for one patch ([`super`]), and per patch `depth_m.<patch>` (m, ≥ 0) and
//! optionally `radius_m.<patch>` (m, > 0, default [`super::DEFAULT_RADIUS_M`]). A patch
//! without a depth column feels nothing (δ = 0 throughout); at least one is needed. Any other
//! column is an error that lists the accepted names (a run's own CSV, with its `felt_key.`
//! columns, is read by [`super::run`] instead).
//!
//! Each patch's stimulus is one contact of key 0 on that patch while its depth is not 0
//! (as [`arns_core::Perception`] takes one stimulus): it holds the patch's first slot, so the
//! patch's `max_contacts` does not matter here.
//!
//! # Output
//! The one-patch columns ([`super::OUTPUT_HEADER`]) with the first patch's values, except
//! `pain_class`, which is the robot's class (as in `arns run --csv`); then per patch
//! `depth_m.<p>,r_delta.<p>,r_eff.<p>,r_v.<p>,p_sigma.<p>,xi.<p>,pain_class.<p>`
//! ([`PATCH_OUTPUT_COLUMNS`]).
//!
//! # The robot class without a controller
//! In a closed-loop run the robot class returns to I once every patch's spiking state is
//! zero *and* the controller's adaptations are back at nominal. Replay has no controller, so
//! the robot returns to I once every patch's spiking state is zero: as for one patch, a
//! replayed class can go back to I earlier than the run's, never later, and each patch's
//! spike columns are the run's when its stimulus is.

use std::io::Read;
use std::path::Path;

use arns_core::skin::{PatchSpec, SkinContact, SkinPerception};
use arns_core::{ArnsConfig, Channel, PainClass};
use nalgebra::{DMatrix, Vector3};

use super::{
    implied_joints, write_error, write_trace, Field, ReplayError, Row, Stats, StimulusReader,
    OUTPUT_HEADER,
};
use crate::csv_file::CsvFile;

/// The columns of each patch in the output, suffixed `.<patch>`.
pub const PATCH_OUTPUT_COLUMNS: [&str; 7] = [
    "depth_m",
    "r_delta",
    "r_eff",
    "r_v",
    "p_sigma",
    "xi",
    "pain_class",
];

/// The output header for `patches`.
pub fn output_header(patches: &[&str]) -> Vec<String> {
    OUTPUT_HEADER
        .split(',')
        .map(str::to_owned)
        .chain(
            patches
                .iter()
                .flat_map(|p| PATCH_OUTPUT_COLUMNS.map(|c| format!("{c}.{p}"))),
        )
        .collect()
}

/// The skin perception of several patches, one stimulus each.
#[derive(Debug, Clone)]
pub struct SkinReplayer {
    perception: SkinPerception,
    /// J_c of the replayed contacts (the perception does not read it).
    j_c: DMatrix<f64>,
    rows: Vec<Row>,
}

impl SkinReplayer {
    /// A quiet skin perception of `patches` (each with its tissue, spiking model and
    /// thresholds) under `robot` (the thermal channel), stepping every `dt_s` s.
    pub fn new(robot: &ArnsConfig, patches: &[PatchSpec], dt_s: f64) -> Result<Self, ReplayError> {
        let n = implied_joints(robot);
        let perception =
            SkinPerception::new(robot, patches, n, dt_s).map_err(|e| ReplayError::Config {
                file: "configuration".into(),
                path: String::new(),
                message: e.to_string(),
            })?;
        let at_rest = Row {
            t_s: 0.0,
            depth_m: 0.0,
            r_delta: 0.0,
            r_eff: 0.0,
            r_v: 0.0,
            p_sigma: 0.0,
            xi: 0.0,
            pain_class: PainClass::I,
            thermal_class: arns_core::ThermalClass::Normal,
        };
        Ok(SkinReplayer {
            rows: vec![at_rest; patches.len()],
            perception,
            j_c: DMatrix::zeros(3, n),
        })
    }

    /// The perception after the latest step.
    pub fn perception(&self) -> &SkinPerception {
        &self.perception
    }

    /// One step: patch i feels `depth_m[i]` from an object of radius `radius_m[i]` (one
    /// contact of key 0; none at depth 0); T_AC reaches the thermal channel. Returns the
    /// robot class and each patch's row (its first slot's spikes, its own class in
    /// `pain_class`), or `None` if the perception rejected the step's input.
    pub fn step(
        &mut self,
        t_s: f64,
        depth_m: &[f64],
        radius_m: &[f64],
        t_ac_counts: f64,
    ) -> Option<(PainClass, &[Row])> {
        let n = self.rows.len().min(depth_m.len()).min(radius_m.len());
        let j_c = &self.j_c;
        let contacts = (0..n).filter(|&p| depth_m[p] != 0.0).map(|p| SkinContact {
            patch: p,
            key: 0,
            depth_m: depth_m[p],
            object_radius_m: radius_m[p],
            u_c: Vector3::x(),
            j_c,
        });
        if self
            .perception
            .check(contacts.clone(), t_ac_counts)
            .is_some()
        {
            return None;
        }
        let robot = self.perception.sense(contacts, t_ac_counts, true);
        let thermal = self.perception.thermal();
        for (p, (patch, row)) in self
            .perception
            .patches()
            .iter()
            .zip(&mut self.rows)
            .enumerate()
        {
            // Key 0 always takes (and keeps) the first slot: the others stay quiet.
            let slot = &patch.slots()[0];
            let s = slot.spikes();
            *row = Row {
                t_s,
                depth_m: depth_m.get(p).copied().unwrap_or(0.0),
                r_delta: s[Channel::R],
                r_eff: slot.r_eff(),
                r_v: s[Channel::Rv],
                p_sigma: s[Channel::P],
                xi: s[Channel::Xi],
                pain_class: patch.class(),
                thermal_class: thermal,
            };
        }
        Some((robot, &self.rows))
    }
}

/// Replays a skin stimulus (`robot`: the scenario's `arns` section; `patches`: the patches
/// in the reader's order), handing the robot class and every patch's row of each step to
/// `sink`, in order. Streams: memory is O(1) in the number of rows.
pub fn replay_skin<R: Read>(
    reader: &mut StimulusReader<R>,
    robot: &ArnsConfig,
    patches: &[PatchSpec],
    mut sink: impl FnMut(PainClass, &[Row]) -> Result<(), ReplayError>,
) -> Result<Stats, ReplayError> {
    let file = reader.file().to_owned();
    let n = patches.len();
    let (mut depth, mut radius) = (vec![0.0; n], vec![0.0; n]);
    // T_s needs the first two rows; they are kept and stepped once it is known.
    let mut first = Vec::with_capacity(2);
    for _ in 0..2 {
        match reader.next_row(&mut depth, &mut radius)? {
            Some((t, t_ac)) => {
                first.push((t, t_ac, depth.clone(), radius.clone(), reader.line()));
            }
            None => return Err(reader.too_short()),
        }
    }
    let dt = first[1].0 - first[0].0;
    let mut rep = SkinReplayer::new(robot, patches, dt)?;
    let mut feed = |rep: &mut SkinReplayer, t: f64, d: &[f64], r: &[f64], t_ac: f64, line| {
        let (robot, rows) = rep.step(t, d, r, t_ac).ok_or_else(|| ReplayError::Line {
            file: file.clone(),
            line,
            message: "the perception rejected this sample (out-of-range stimulus)".into(),
        })?;
        sink(robot, rows)
    };
    for (t, t_ac, d, r, line) in &first {
        feed(&mut rep, *t, d, r, *t_ac, *line)?;
    }
    let mut last = first[1].0;
    while let Some((t, t_ac)) = reader.next_row(&mut depth, &mut radius)? {
        let line = reader.line();
        feed(&mut rep, t, &depth, &radius, t_ac, line)?;
        last = t;
    }
    Ok(Stats {
        rows: reader.rows(),
        dt_s: dt,
        t_first_s: first[0].0,
        t_last_s: last,
    })
}

/// Replays a skin stimulus file (`robot`: the scenario's `arns` section; `patches`: name and
/// patch, in the output's order) into `output` (`OUTPUT.partial`, renamed when complete;
/// removed on any error).
pub fn replay_skin_file(
    input: &Path,
    output: &Path,
    robot: &ArnsConfig,
    patches: &[(String, PatchSpec)],
) -> Result<Stats, ReplayError> {
    let names: Vec<&str> = patches.iter().map(|(n, _)| n.as_str()).collect();
    let specs: Vec<PatchSpec> = patches.iter().map(|(_, p)| p.clone()).collect();
    let mut reader = StimulusReader::open_patches(input, &names)?;
    write_trace(output, output_header(&names), |out| {
        replay_skin(&mut reader, robot, &specs, |robot, rows| {
            write_skin_row(out, robot, rows).map_err(write_error(output))
        })
    })
}

/// One output row ([`output_header`]'s columns) field by field: the first patch's columns
/// with the robot class, then every patch's.
pub fn skin_fields(robot: PainClass, rows: &[Row], mut f: impl FnMut(Field)) {
    let Some(lead) = rows.first() else {
        return;
    };
    for v in [
        lead.t_s,
        lead.depth_m,
        lead.r_delta,
        lead.r_eff,
        lead.r_v,
        lead.p_sigma,
        lead.xi,
    ] {
        f(Field::Float(v));
    }
    f(Field::Class(robot.as_number()));
    f(Field::Class(lead.thermal_class.as_number()));
    for r in rows {
        for v in [r.depth_m, r.r_delta, r.r_eff, r.r_v, r.p_sigma, r.xi] {
            f(Field::Float(v));
        }
        f(Field::Class(r.pain_class.as_number()));
    }
}

/// Writes one output row ([`skin_fields`]) and ends it.
fn write_skin_row(out: &mut CsvFile, robot: PainClass, rows: &[Row]) -> std::io::Result<()> {
    let mut done = Ok(());
    skin_fields(robot, rows, |field| {
        if done.is_ok() {
            done = field.write(out);
        }
    });
    done?;
    out.end_row()
}
