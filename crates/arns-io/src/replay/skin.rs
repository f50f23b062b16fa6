//! Replay of a whole-arm skin: one stimulus per tissue patch (`depth_m.<patch>`,
//! `radius_m.<patch>` columns), each patch's own perception (tissue, spiking, thresholds),
//! and the robot class across patches by the reflex-graph rules of
//! [`arns_core::interpretation::ReflexGraph`].
//!
//! # Input
//! `t` and `t_ac` as for one patch ([`super`]), and per patch `depth_m.<patch>` (m, ≥ 0) and
//! optionally `radius_m.<patch>` (m, > 0, default [`super::DEFAULT_RADIUS_M`]). A patch
//! without a depth column feels nothing (δ = 0 throughout); at least one is needed. Any other
//! column is an error that lists the accepted names.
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

use std::path::Path;

use arns_core::interpretation::ReflexGraph;
use arns_core::{ArnsConfig, PainClass, Perception};

use super::{
    implied_joints, write_error, write_trace, ReplayError, Row, Stats, StimulusReader,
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

/// Several patches' perceptions and the robot class across them.
#[derive(Debug, Clone)]
pub struct SkinReplayer {
    patches: Vec<Perception>,
    robot: ReflexGraph,
    rows: Vec<Row>,
}

impl SkinReplayer {
    /// Quiet perceptions, one per patch configuration (each a whole `arns` configuration
    /// with that patch's tissue, spiking model and thresholds), stepping every `dt_s` s.
    pub fn new(patches: &[ArnsConfig], dt_s: f64) -> Result<Self, ReplayError> {
        let perceptions = patches
            .iter()
            .enumerate()
            .map(|(i, cfg)| {
                Perception::new(cfg, implied_joints(cfg), dt_s).map_err(|e| ReplayError::Config {
                    file: "configuration".into(),
                    path: format!("patches[{i}]"),
                    message: e.to_string(),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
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
            rows: vec![at_rest; perceptions.len()],
            patches: perceptions,
            robot: ReflexGraph::new(),
        })
    }

    /// One step: patch i feels `depth_m[i]` from an object of radius `radius_m[i]`; T_AC
    /// reaches the thermal channel. Returns the robot class and each patch's row (its own
    /// class in `pain_class`), or `None` if a perception rejected its sample.
    pub fn step(
        &mut self,
        t_s: f64,
        depth_m: &[f64],
        radius_m: &[f64],
        t_ac_counts: f64,
    ) -> Option<(PainClass, &[Row])> {
        let mut worst = PainClass::I;
        let mut all_zero = true;
        for (i, (p, row)) in self.patches.iter_mut().zip(&mut self.rows).enumerate() {
            let o = p.step(depth_m[i], radius_m[i], t_ac_counts);
            if o.fault.is_some() {
                return None;
            }
            *row = Row::from_output(t_s, depth_m[i], &o);
            worst = worst.max(o.pain);
            all_zero &= o.spikes.is_zero();
        }
        Some((self.robot.update(worst, all_zero), &self.rows))
    }
}

/// Replays a skin stimulus file (`patches`: name and configuration, in the output's order)
/// into `output` (`OUTPUT.partial`, renamed when complete; removed on any error).
pub fn replay_skin_file(
    input: &Path,
    output: &Path,
    patches: &[(String, ArnsConfig)],
) -> Result<Stats, ReplayError> {
    let names: Vec<&str> = patches.iter().map(|(n, _)| n.as_str()).collect();
    let mut reader = StimulusReader::open_patches(input, &names)?;
    let file = reader.file().to_owned();
    let n = patches.len();
    let (mut depth, mut radius) = (vec![0.0; n], vec![0.0; n]);
    write_trace(output, output_header(&names), |out| {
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
        let configs: Vec<ArnsConfig> = patches.iter().map(|(_, c)| c.clone()).collect();
        let mut rep = SkinReplayer::new(&configs, dt)?;
        let mut write =
            |rep: &mut SkinReplayer, t: f64, d: &[f64], r: &[f64], t_ac: f64, line: u64| {
                let (robot, rows) = rep.step(t, d, r, t_ac).ok_or_else(|| ReplayError::Line {
                    file: file.clone(),
                    line,
                    message: "the perception rejected this sample (out-of-range stimulus)".into(),
                })?;
                write_skin_row(out, robot, rows).map_err(write_error(output))
            };
        for (t, t_ac, d, r, line) in &first {
            write(&mut rep, *t, d, r, *t_ac, *line)?;
        }
        let mut last = first[1].0;
        while let Some((t, t_ac)) = reader.next_row(&mut depth, &mut radius)? {
            let line = reader.line();
            write(&mut rep, t, &depth, &radius, t_ac, line)?;
            last = t;
        }
        Ok(Stats {
            rows: reader.rows(),
            dt_s: dt,
            t_first_s: first[0].0,
            t_last_s: last,
        })
    })
}

/// One output row: the first patch's columns with the robot class, then every patch's.
fn write_skin_row(out: &mut CsvFile, robot: PainClass, rows: &[Row]) -> std::io::Result<()> {
    let lead = Row {
        pain_class: robot,
        ..rows[0]
    };
    lead.write_fields(out)?;
    for r in rows {
        out.floats(&[r.depth_m, r.r_delta, r.r_eff, r.r_v, r.p_sigma, r.xi])?;
        out.ints(&[u64::from(r.pain_class.as_number())])?;
    }
    out.end_row()
}
