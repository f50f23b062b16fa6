//! Replay of a run's own CSV: the trace `arns run S --csv RUN.csv` wrote, fed back through the
//! same skin perception ([`SkinPerception`]: slot assignment, per-slot spiking, per-patch
//! class, robot class, thermal class) gives every patch's class again, bit for bit
//! (`arns replay RUN.csv --scenario S`, `arns.replay(RUN.csv, scenario=...)`).
//!
//! # What is needed from the scenario ([`SkinSetup`])
//! Its `arns` section, its patches (`robot.patches` in name order, each with its own tissue,
//! spiking model, thresholds and `max_contacts`; or, for `robot.tissue_geoms`, the one patch
//! [`FINGERTIP`] with one contact slot and `arns`'s own tissue, spiking and thresholds), its
//! `timestep_s` and the times of its human resets (`{"reset": null}` events). The CLI builds
//! it from the scenario it loads; [`SkinSetup::from_scenario_json`] reads it from the resolved
//! JSON that `arns show S` prints (the Python binding has no scenario catalog). Other scenario
//! fields are ignored there; a scenario that still has `extends` or `set` is refused (resolve
//! it with `arns show` first).
//!
//! # Input: the run's CSV
//! Read by name, in any order (the run's column order is not relied on):
//!
//! | column | meaning |
//! |---|---|
//! | `t` | s, strictly increasing with the scenario's `timestep_s` as its step (within [`super::DT_TOLERANCE_S`]) |
//! | `t_ac` | BioTac counts, the thermal channel's input |
//! | `felt_key.<patch>.<k>` | the contact key slot k of the patch felt this step (the touching body's MuJoCo id, an integer ≥ 0); -1 (as the run writes it) or empty when it felt nothing |
//! | `felt_depth_m.<patch>.<k>` | its depth δ ≥ 0, m (0 or empty when it felt nothing) |
//! | `felt_radius_m.<patch>.<k>` | its object radius r_c > 0, m (0 or empty when it felt nothing) |
//!
//! The three `felt_*` columns are needed for every patch of the scenario and each of its
//! slots k in 0..max_contacts; a `felt_*` column of a patch or slot the scenario does not
//! have is an error (the CSV is of another scenario), and so is a key that appears twice in
//! one patch's slots in one row. Every other column (`pain_class`, `pain_class.<patch>`, the
//! joints, …) is ignored: a run's CSV is read as it is. A file is taken for a run's CSV when
//! its header has a `felt_key.` column ([`is_run_csv`]); otherwise it is a stimulus
//! ([`super`], [`super::skin`]). Errors name the file, the line (the header is line 1), the
//! column and the value.
//!
//! # Stepping
//! Each row is one step. A human reset of the scenario is applied before the step it fired
//! at in the run (the first with `at_s` ≤ t + T_s/2, as the simulation's script fires it).
//! Every slot with a key (≥ 0) becomes one [`SkinContact`] (its patch, key, depth and
//! radius; u_c = x̂ and a zero J_c, which the perception does not read): held keys keep their
//! slots, new ones take free slots deepest first, so each contact lands in the slot it had in
//! the run. (Contacts that overflowed a patch were never felt and are not in the CSV; they
//! did not change any slot.) After each step the replay checks that every slot felt what the
//! run's slot felt, and stops with an error at the first line where it does not (the CSV is
//! not of this scenario, or was edited). Without a controller the robot class returns to I
//! on s = 0 alone, so the replayed `pain_class` can go back to I earlier than the run's (never
//! later); each patch's class, the spikes and the thermal class are the run's.
//!
//! # Output
//! The columns of [`run_output_header`]: first `t,t_ac,r_delta,r_eff,r_v,p_sigma,xi,
//! pain_class,thermal_class` ([`RUN_LEAD_COLUMNS`]: the input's t and T_AC; the spiking state
//! and r_eff of the skin's loudest slot, which are the run's columns of the same names; the
//! robot class without controller; the thermal class), then `pain_class.<patch>` for every
//! patch (the run's own per-patch classes), then for every patch and slot k
//! `r_delta.<patch>.<k>,r_eff.<patch>.<k>,r_v.<patch>.<k>,p_sigma.<patch>.<k>,xi.<patch>.<k>`
//! ([`SLOT_OUTPUT_COLUMNS`]). Floats in shortest round-trip form, classes 1..=4 (thermal 1
//! or 2).
//!
//! # Not reproduced
//! A step in which the run's controller faulted (an invalid input from the simulation: the
//! safe state, class IV latched without stepping the tissue) is not marked in the CSV; the
//! replay steps it like any other.

use std::fs::File;
use std::io::Read;
use std::path::Path;

use arns_core::skin::{Felt, PatchSpec, SkinContact, SkinPerception};
use arns_core::Channel;
use nalgebra::{DMatrix, Vector3};

use super::reader::Lines;
use super::{config_error, implied_joints, write_error, write_trace, Field, ReplayError, Stats};
use crate::csv_file::CsvFile;

mod reader;
mod setup;

pub use reader::RunReader;
pub use setup::SkinSetup;

/// The name of the one patch of a `robot.tissue_geoms` scenario (as the simulation names it).
pub const FINGERTIP: &str = "fingertip";

/// `max_contacts` of a `robot.patches` entry that gives none (the scenario file's default).
pub const DEFAULT_MAX_CONTACTS: usize = 4;

/// The `felt_key` of a slot that felt nothing, as the run writes it (an empty field is read
/// the same way).
pub const NO_KEY: &str = "-1";

/// The columns of each contact slot in a run's CSV, suffixed `.<patch>.<k>`.
pub const FELT_COLUMNS: [&str; 3] = ["felt_key", "felt_depth_m", "felt_radius_m"];

/// The leading columns of a run replay's output.
pub const RUN_LEAD_COLUMNS: [&str; 9] = [
    "t",
    "t_ac",
    "r_delta",
    "r_eff",
    "r_v",
    "p_sigma",
    "xi",
    "pain_class",
    "thermal_class",
];

/// The columns of each contact slot in a run replay's output, suffixed `.<patch>.<k>`.
pub const SLOT_OUTPUT_COLUMNS: [&str; 5] = ["r_delta", "r_eff", "r_v", "p_sigma", "xi"];

/// The output header of a run replay for `setup` (see the module docs).
pub fn run_output_header(setup: &SkinSetup) -> Vec<String> {
    let lead = RUN_LEAD_COLUMNS.iter().map(|c| (*c).to_owned());
    let classes = setup.patches.iter().map(|(n, _)| format!("pain_class.{n}"));
    let slots = setup
        .slot_names()
        .flat_map(|(p, k)| SLOT_OUTPUT_COLUMNS.map(|c| format!("{c}.{p}.{k}")));
    lead.chain(classes).chain(slots).collect()
}

/// Whether the file's header has a `felt_key.` column (a run's CSV). False when the header
/// cannot be read: the stimulus reader then says why.
pub fn is_run_csv(path: &Path) -> bool {
    let Ok(f) = File::open(path) else {
        return false;
    };
    match Lines::new(f, "", "") {
        Ok((_, names)) => names.iter().any(|n| n.starts_with("felt_key.")),
        Err(_) => false,
    }
}

/// The skin perception stepped on a run's contacts (see the module docs).
#[derive(Debug, Clone)]
pub struct RunReplayer {
    perception: SkinPerception,
    /// Per slot: its patch index and its name `<patch>.<k>`.
    patch_of: Vec<usize>,
    slot_names: Vec<String>,
    /// Reset times, ascending, and the next one to apply.
    resets: Vec<f64>,
    next_reset: usize,
    dt_s: f64,
    j_c: DMatrix<f64>,
    /// This step's contacts (slot indices) in the order they are handed to the perception.
    order: Vec<usize>,
}

impl RunReplayer {
    /// A quiet perception of `setup`'s patches (validated: [`SkinSetup::validate`]).
    pub fn new(setup: &SkinSetup) -> Result<Self, ReplayError> {
        setup.validate("scenario")?;
        let n = implied_joints(&setup.arns);
        let specs: Vec<PatchSpec> = setup.patches.iter().map(|(_, p)| p.clone()).collect();
        let perception = SkinPerception::new(&setup.arns, &specs, n, setup.dt_s)
            .map_err(|e| config_error("scenario", "", e.to_string()))?;
        let mut resets = setup.reset_at_s.clone();
        resets.sort_by(f64::total_cmp);
        let patch_of = setup
            .patches
            .iter()
            .enumerate()
            .flat_map(|(i, (_, p))| std::iter::repeat_n(i, p.max_contacts))
            .collect();
        Ok(RunReplayer {
            perception,
            patch_of,
            slot_names: setup
                .slot_names()
                .map(|(p, k)| format!("{p}.{k}"))
                .collect(),
            resets,
            next_reset: 0,
            dt_s: setup.dt_s,
            j_c: DMatrix::zeros(3, n),
            order: Vec::with_capacity(setup.slots()),
        })
    }

    /// The perception (patches, slots, classes) after the latest step.
    pub fn perception(&self) -> &SkinPerception {
        &self.perception
    }

    /// One step at time `t_s` (s) with T_AC `t_ac_counts` and what each slot felt in the run
    /// (patch by patch, slot by slot; valid values, as [`RunReader`] gives them). Applies the
    /// resets due first. Errors (a message) when the step's input is rejected or a slot does
    /// not feel what the run's felt.
    pub fn step(&mut self, t_s: f64, t_ac_counts: f64, felt: &[Felt]) -> Result<(), String> {
        if felt.len() != self.patch_of.len() {
            return Err(format!(
                "{} contact slots, expected {}",
                felt.len(),
                self.patch_of.len()
            ));
        }
        let due = t_s + 0.5 * self.dt_s;
        let mut reset = false;
        while self
            .resets
            .get(self.next_reset)
            .is_some_and(|&at| at <= due)
        {
            self.next_reset += 1;
            reset = true;
        }
        if reset {
            self.perception.reset();
        }
        // New contacts of equal depth go to the lowest free slot first, then to released
        // ones: handing the contacts recorded in free slots first, each group in slot order,
        // puts each into its recorded slot (held keys find theirs by key).
        self.order.clear();
        for free in [true, false] {
            let slots = self.perception.patches().iter().flat_map(|p| p.slots());
            for (i, s) in slots.enumerate() {
                if felt[i].key.is_some() && s.key().is_none() == free {
                    self.order.push(i);
                }
            }
        }
        let (j_c, patch_of) = (&self.j_c, &self.patch_of);
        let contacts = self.order.iter().map(|&i| SkinContact {
            patch: patch_of[i],
            key: felt[i].key.unwrap_or(0),
            depth_m: felt[i].depth_m,
            object_radius_m: felt[i].object_radius_m,
            u_c: Vector3::x(),
            j_c,
        });
        if let Some(fault) = self.perception.check(contacts.clone(), t_ac_counts) {
            return Err(format!("the perception rejected this step: {fault}"));
        }
        self.perception.sense(contacts, t_ac_counts, true);
        let slots = self.perception.patches().iter().flat_map(|p| p.slots());
        for ((s, want), name) in slots.zip(felt).zip(&self.slot_names) {
            let got = s.felt();
            if got != *want {
                return Err(format!(
                    "slot {name} felt {} in the run but {} in the replay: the CSV is not of a run of this scenario (or was edited)",
                    felt_text(want),
                    felt_text(&got)
                ));
            }
        }
        Ok(())
    }

    /// The output row of the latest step at (`t_s`, `t_ac_counts`), field by field in
    /// [`run_output_header`]'s order.
    pub fn fields(&self, t_s: f64, t_ac_counts: f64, mut f: impl FnMut(Field)) {
        let p = &self.perception;
        let (s, r_eff) = p.loudest();
        f(Field::Float(t_s));
        f(Field::Float(t_ac_counts));
        for v in [
            s[Channel::R],
            r_eff,
            s[Channel::Rv],
            s[Channel::P],
            s[Channel::Xi],
        ] {
            f(Field::Float(v));
        }
        f(Field::Class(p.class().as_number()));
        f(Field::Class(p.thermal().as_number()));
        for patch in p.patches() {
            f(Field::Class(patch.class().as_number()));
        }
        for slot in p.patches().iter().flat_map(|p| p.slots()) {
            let s = slot.spikes();
            for v in [
                s[Channel::R],
                slot.r_eff(),
                s[Channel::Rv],
                s[Channel::P],
                s[Channel::Xi],
            ] {
                f(Field::Float(v));
            }
        }
    }

    /// Writes the output row of the latest step ([`RunReplayer::fields`]) and ends it.
    pub fn write_csv(&self, t_s: f64, t_ac_counts: f64, out: &mut CsvFile) -> std::io::Result<()> {
        let mut done = Ok(());
        self.fields(t_s, t_ac_counts, |field| {
            if done.is_ok() {
                done = field.write(out);
            }
        });
        done?;
        out.end_row()
    }
}

fn felt_text(f: &Felt) -> String {
    match f.key {
        Some(k) => format!(
            "key {k} at depth {:?} m, radius {:?} m",
            f.depth_m, f.object_radius_m
        ),
        None => "nothing".to_owned(),
    }
}

/// Replays a run's CSV, handing the replayer after each step and the row's (t, T_AC) to
/// `sink`, in order. Streams: memory is O(1) in the number of rows.
pub fn replay_run<R: Read>(
    reader: &mut RunReader<R>,
    setup: &SkinSetup,
    mut sink: impl FnMut(&RunReplayer, f64, f64) -> Result<(), ReplayError>,
) -> Result<Stats, ReplayError> {
    let mut rep = RunReplayer::new(setup)?;
    let mut felt = vec![Felt::default(); reader.slots()];
    let mut first = None;
    let mut last = 0.0;
    while let Some((t, t_ac)) = reader.next_row(&mut felt)? {
        rep.step(t, t_ac, &felt)
            .map_err(|message| ReplayError::Line {
                file: reader.file().to_owned(),
                line: reader.line(),
                message,
            })?;
        sink(&rep, t, t_ac)?;
        first.get_or_insert(t);
        last = t;
    }
    reader.stats(setup, first, last)
}

/// Replays the run's CSV `input` into `output` ([`run_output_header`]'s columns) as
/// `OUTPUT.partial`, renamed to `OUTPUT` when complete (removed on any error).
pub fn replay_run_file(
    input: &Path,
    output: &Path,
    setup: &SkinSetup,
) -> Result<Stats, ReplayError> {
    let mut reader = RunReader::open(input, setup)?;
    write_trace(output, run_output_header(setup), |out| {
        replay_run(&mut reader, setup, |rep, t, t_ac| {
            rep.write_csv(t, t_ac, out).map_err(write_error(output))
        })
    })
}

/// Validates a run's CSV completely (header and values) without replaying it.
pub fn check_run_file(input: &Path, setup: &SkinSetup) -> Result<Stats, ReplayError> {
    let mut reader = RunReader::open(input, setup)?;
    let mut felt = vec![Felt::default(); reader.slots()];
    let mut first = None;
    let mut last = 0.0;
    while let Some((t, _)) = reader.next_row(&mut felt)? {
        first.get_or_insert(t);
        last = t;
    }
    reader.stats(setup, first, last)
}
