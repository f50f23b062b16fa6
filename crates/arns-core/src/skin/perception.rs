//! [`SkinPerception`]: the skin without its controller. Its patches, their contact slots,
//! the binding of a step's contacts to slots, and the classes (see the parent module's docs).

use std::borrow::Borrow;

use nalgebra::{DMatrix, Vector3};

use super::{PatchSpec, SkinContact};
use crate::config::{ArnsConfig, ConfigError};
use crate::interpretation::{
    PainClass, PainInterpreter, ReflexGraph, ThermalClass, ThermalMonitor,
};
use crate::spiking::{Channel, SpikeEncoder, SpikeState};
use crate::step::{check_contact, check_t_ac, check_touch, Fault, Felt, Overflow};
use crate::tissue::Tissue;

/// One slot of a patch's pool.
#[derive(Debug, Clone)]
pub struct Slot {
    pub(super) encoder: SpikeEncoder,
    pub(super) key: Option<u64>,
    pub(super) seen: bool,
    pub(super) in_contact: bool,
    pub(super) depth_m: f64,
    pub(super) radius_m: f64,
    pub(super) s_prev: SpikeState,
    pub(super) u_c: Vector3<f64>,
    pub(super) j_c: DMatrix<f64>,
}

impl Slot {
    /// The contact key it holds, if any.
    pub fn key(&self) -> Option<u64> {
        self.key
    }
    /// Whether its contact was reported this step.
    pub fn in_contact(&self) -> bool {
        self.in_contact
    }
    /// Its spiking state s of this step.
    pub fn spikes(&self) -> SpikeState {
        self.encoder.state()
    }
    /// Its spike encoder (stack inspection).
    pub fn encoder(&self) -> &SpikeEncoder {
        &self.encoder
    }
    /// What it felt this step.
    pub fn felt(&self) -> Felt {
        if self.in_contact {
            Felt {
                key: self.key,
                depth_m: self.depth_m,
                object_radius_m: self.radius_m,
            }
        } else {
            Felt::default()
        }
    }
    fn take(&mut self, c: &SkinContact<'_>) {
        self.seen = true;
        self.depth_m = c.depth_m;
        self.radius_m = c.object_radius_m;
        self.u_c = c.u_c / c.u_c.norm();
        self.j_c.copy_from(c.j_c);
    }
    /// Its r_eff of this step (Eq. (11)).
    pub fn r_eff(&self) -> f64 {
        self.encoder.r_eff()
    }
    fn quiet(&self) -> bool {
        self.encoder.state().is_zero()
            && self.encoder.r_eff() == 0.0
            && self.encoder.stack().is_empty()
    }
    /// The order in which the record's spiking state is chosen across slots: the largest
    /// p(σ) (the switching channel), then the largest ξ (a contact's memory after it
    /// ended), then r.
    fn loudness(&self) -> (f64, f64, f64) {
        let s = self.encoder.state();
        (s[Channel::P], s[Channel::Xi], s[Channel::R])
    }
}

/// A patch's state.
#[derive(Debug, Clone)]
pub struct Patch {
    pub(super) tissue: Tissue,
    /// The patch's thresholds: a slot's instantaneous level (its memory is `graph`'s).
    pub(super) levels: PainInterpreter,
    pub(super) graph: ReflexGraph,
    pub(super) slots: Vec<Slot>,
    pub(super) overflow: Overflow,
    /// Keys not felt in the previous step and in this one (capacity kept across steps).
    pub(super) unfelt: Vec<u64>,
    pub(super) unfelt_now: Vec<u64>,
}

impl Patch {
    /// The patch's class.
    pub fn class(&self) -> PainClass {
        self.graph.class()
    }
    /// Its contact slots.
    pub fn slots(&self) -> &[Slot] {
        &self.slots
    }
    /// Its tissue.
    pub fn tissue(&self) -> &Tissue {
        &self.tissue
    }
    /// Contacts it could not feel ([`Overflow`]).
    pub fn overflow(&self) -> Overflow {
        self.overflow
    }

    fn overflowed(&mut self, key: u64) {
        self.overflow.now += 1;
        if !self.unfelt.contains(&key) {
            self.overflow.contacts += 1;
        }
        self.unfelt_now.push(key);
    }
}

/// Tissue → spiking → interpretation for every patch, the robot class across patches and
/// the thermal class: the skin without its controller (see the module docs).
#[derive(Debug, Clone)]
pub struct SkinPerception {
    pub(super) n: usize,
    pub(super) patches: Vec<Patch>,
    pub(super) robot: ReflexGraph,
    pub(super) thermal: ThermalMonitor,
}

impl SkinPerception {
    /// Quiet patches for a robot of `n_joints` joints (the column count of every J_c),
    /// stepping every `dt_s` s: `robot` gives the thermal channel, `patches` the patches.
    /// Errors name `patches[i].<path>`.
    pub fn new(
        robot: &ArnsConfig,
        patches: &[PatchSpec],
        n_joints: usize,
        dt_s: f64,
    ) -> Result<Self, ConfigError> {
        robot.validate(n_joints)?;
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(ConfigError::invalid("dt_s", dt_s, "finite and > 0"));
        }
        if patches.is_empty() {
            return Err(ConfigError::invalid("patches", 0, "at least one patch"));
        }
        let mut built = Vec::with_capacity(patches.len());
        for (i, p) in patches.iter().enumerate() {
            if p.max_contacts == 0 {
                return Err(ConfigError::invalid(
                    format!("patches[{i}].max_contacts"),
                    0,
                    ">= 1",
                ));
            }
            p.config(robot)
                .validate(n_joints)
                .map_err(|e| e.within(&format!("patches[{i}]")))?;
            let slot = Slot {
                encoder: SpikeEncoder::new(&p.spiking, dt_s),
                key: None,
                seen: false,
                in_contact: false,
                depth_m: 0.0,
                radius_m: 1.0,
                s_prev: SpikeState::ZERO,
                u_c: Vector3::zeros(),
                j_c: DMatrix::zeros(3, n_joints),
            };
            built.push(Patch {
                tissue: Tissue::new(&p.tissue),
                levels: PainInterpreter::new(&p.interpretation),
                graph: ReflexGraph::new(),
                slots: vec![slot; p.max_contacts],
                overflow: Overflow::default(),
                unfelt: Vec::with_capacity(UNFELT_CAPACITY),
                unfelt_now: Vec::with_capacity(UNFELT_CAPACITY),
            });
        }
        Ok(SkinPerception {
            n: n_joints,
            patches: built,
            robot: ReflexGraph::new(),
            thermal: ThermalMonitor::new(&robot.thermal, dt_s),
        })
    }

    /// The patches, in [`SkinPerception::new`]'s order.
    pub fn patches(&self) -> &[Patch] {
        &self.patches
    }
    /// The robot class.
    pub fn class(&self) -> PainClass {
        self.robot.class()
    }
    /// The thermal class.
    pub fn thermal(&self) -> ThermalClass {
        self.thermal.class()
    }
    /// Whether the thermal class entered Hot in the latest step.
    pub fn thermal_entered(&self) -> bool {
        self.thermal.just_entered()
    }
    /// The joint count (columns of every J_c).
    pub fn n_joints(&self) -> usize {
        self.n
    }

    /// The spiking state and r_eff the record shows: those of the loudest slot
    /// ([`Slot`]'s order: p(σ), then ξ, then r; the first such slot on a tie).
    pub fn loudest(&self) -> (SpikeState, f64) {
        let loudest = self
            .patches
            .iter()
            .flat_map(|p| p.slots())
            .fold(None::<&Slot>, |best, s| match best {
                Some(b) if b.loudness() >= s.loudness() => Some(b),
                _ => Some(s),
            });
        loudest.map_or((SpikeState::ZERO, 0.0), |s| (s.spikes(), s.r_eff()))
    }

    /// Human reset (leaves class IV): every class back to I, thermal Normal. The slots'
    /// tissue/spiking memory is physical and kept.
    pub fn reset(&mut self) {
        self.robot.reset();
        for p in &mut self.patches {
            p.graph.reset();
        }
        self.thermal.reset();
    }

    /// The first invalid input of a step, if any: for each contact its patch index, depth,
    /// radius, J_c size, u_c and J_c, then T_AC.
    pub fn check<'c, I>(&self, contacts: I, t_ac_counts: f64) -> Option<Fault>
    where
        I: IntoIterator,
        I::Item: Borrow<SkinContact<'c>>,
    {
        for c in contacts {
            let c = c.borrow();
            if c.patch >= self.patches.len() {
                return Some(Fault::Dimension {
                    field: "contact.patch",
                    got: c.patch,
                    expected: self.patches.len(),
                });
            }
            if let Some(f) = check_touch(c.depth_m, c.object_radius_m) {
                return Some(f);
            }
            if c.j_c.nrows() != 3 || c.j_c.ncols() != self.n {
                return Some(Fault::Dimension {
                    field: "contact.j_c",
                    got: c.j_c.len(),
                    expected: 3 * self.n,
                });
            }
            if let Some(f) = check_contact(&c.u_c, c.j_c) {
                return Some(f);
            }
        }
        check_t_ac(t_ac_counts)
    }

    /// The safe state's class: IV, latched.
    pub fn force_severe(&mut self) {
        self.robot.force_severe();
    }

    /// One step of valid inputs ([`SkinPerception::check`]): binds the contacts to slots,
    /// steps every slot (a free or released one at depth 0), updates each patch's class, the
    /// robot class (back to I only with `recovered`: the caller's own recovery, e.g. the
    /// controller's adaptations back at nominal) and the thermal class. Returns the robot
    /// class.
    pub fn sense<'c, I>(&mut self, contacts: I, t_ac_counts: f64, recovered: bool) -> PainClass
    where
        I: IntoIterator,
        I::IntoIter: Clone,
        I::Item: Borrow<SkinContact<'c>>,
    {
        self.assign(contacts.into_iter());
        let mut worst = PainClass::I;
        let mut all_zero = true;
        for patch in &mut self.patches {
            let mut level = PainClass::I;
            let mut patch_zero = true;
            for slot in &mut patch.slots {
                let depth = if slot.seen { slot.depth_m } else { 0.0 };
                let s = slot.encoder.step(&patch.tissue, depth, slot.radius_m);
                slot.in_contact = slot.seen;
                if !slot.seen && slot.key.is_some() && slot.quiet() {
                    slot.key = None;
                }
                patch_zero &= s.is_zero();
                level = level.max(patch.levels.level(&s));
            }
            worst = worst.max(patch.graph.update(level, patch_zero));
            all_zero &= patch_zero;
        }
        self.thermal.update(t_ac_counts);
        self.robot.update(worst, recovered && all_zero)
    }

    /// Binds this step's contacts to slots (see the module docs: held keys keep their slot,
    /// new ones take free slots deepest first, then released ones, the rest overflow).
    fn assign<'c, I>(&mut self, contacts: I)
    where
        I: Iterator + Clone,
        I::Item: Borrow<SkinContact<'c>>,
    {
        for p in &mut self.patches {
            for slot in &mut p.slots {
                slot.seen = false;
            }
            p.overflow.now = 0;
            std::mem::swap(&mut p.unfelt, &mut p.unfelt_now);
            p.unfelt_now.clear();
        }
        // Held keys (a key reported twice keeps its deeper report).
        for c in contacts.clone() {
            let c = c.borrow();
            let patch = &mut self.patches[c.patch];
            if let Some(slot) = patch.slots.iter_mut().find(|s| s.key == Some(c.key)) {
                if !slot.seen || c.depth_m > slot.depth_m {
                    slot.take(c);
                }
            }
        }
        // New keys, deepest first, into free slots, then into released ones.
        for (pi, patch) in self.patches.iter_mut().enumerate() {
            loop {
                let slots = &patch.slots;
                let held = |k: u64| slots.iter().any(|s| s.key == Some(k));
                let new = contacts
                    .clone()
                    .filter(|c| c.borrow().patch == pi && !held(c.borrow().key));
                let Some(c) = new.clone().fold(None::<SkinContact<'c>>, |best, c| {
                    let c = *c.borrow();
                    match best {
                        Some(b) if b.depth_m >= c.depth_m => Some(b),
                        _ => Some(c),
                    }
                }) else {
                    break;
                };
                let slot = match patch.slots.iter().position(|s| s.key.is_none()) {
                    Some(i) => Some(i),
                    None => patch.slots.iter().position(|s| !s.seen),
                };
                match slot {
                    Some(i) => {
                        let slot = &mut patch.slots[i];
                        slot.key = Some(c.key);
                        slot.take(&c);
                    }
                    None => {
                        // Every slot holds a contact of this step: the remaining new ones
                        // are not felt.
                        for c in contacts.clone() {
                            let c = c.borrow();
                            let held = patch.slots.iter().any(|s| s.key == Some(c.key));
                            if c.patch == pi && !held {
                                patch.overflowed(c.key);
                            }
                        }
                        break;
                    }
                }
            }
            if patch.overflow.now > 0 {
                patch.overflow.steps += 1;
            }
        }
    }
}

/// Distinct unfelt contacts a patch tracks without allocating (more grow the list once).
const UNFELT_CAPACITY: usize = 8;
