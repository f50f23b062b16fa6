//! A nervous skin of several tissue patches, several contacts at once: per-contact
//! perception from preallocated pools, a class per patch, the robot class across patches, and
//! one controller.
//!
//! [`crate::Nervous`] feels through one contact; [`Skin`] generalises it for a robot touched at
//! several places (forearm, upper arm, fingertip):
//!
//! - **Patches.** Each [`PatchSpec`] has its own tissue, spiking model and thresholds, and
//!   a pool of `max_contacts` contact slots allocated at start (no allocation per step).
//! - **Contacts.** The caller reports this step's contacts as [`SkinContact`]s: the patch, a
//!   `key` that stays the same while the same contact lasts (e.g. the touching geom: several
//!   MuJoCo contact points between one pair of geoms are merged into one contact by the
//!   caller), depth, object radius, u_c and J_c. A contact keeps its slot, and so its
//!   tissue → spiking state (ΔR stack, r_v, ξ), for as long as the key is reported. A slot
//!   whose contact is no longer reported is stepped at depth 0 (ξ decays, the stack releases)
//!   and is free again once it is quiet (s = 0, nothing firing, stack empty). A contact that
//!   slides from one patch onto another is a new contact on the second patch (its key there
//!   is new), while its slot on the first decays.
//! - **Overflow.** New contacts take free slots deepest first. When no slot is free, a new
//!   contact takes over a *released* slot (one whose contact is no longer reported and
//!   still decays), and goes on from its tissue memory (ξ, ΔR stack): the patch is one piece
//!   of tissue, and a patch that could not feel a new contact while an old one's memory
//!   fades would be numb exactly when it is touched again. (With one slot this is the
//!   paper's single fingertip: one encoder whatever touches it.) Contacts already reported
//!   keep their slot (their state is not cut short). Only contacts beyond `max_contacts`
//!   *at once* are not felt: the shallowest new ones; they are counted per patch
//!   ([`Patch::overflow`]: distinct contacts, counted once per unbroken run of steps unfelt,
//!   and steps with any).
//! - **Classes.** Each slot's spiking state gives an instantaneous level (its patch's
//!   thresholds); a patch's class is a [`ReflexGraph`] driven by its worst slot and returns to
//!   I once all its slots are quiet. The robot class is a [`ReflexGraph`] driven by the worst
//!   patch: it rises at once, never steps down to a lower painful class, returns to I only
//!   when every patch is at I, every s = 0 and the controller has recovered, and IV on any
//!   patch latches it.
//! - **Control.** Every slot in contact is a [`ContactDrive`] of the one [`PainController`]
//!   (see its "Several contacts" doc); the robot class selects the gains.
//!
//! [`SkinPerception`] is the part without the controller (tissue → spiking → interpretation
//! for every patch, the robot class, the thermal class): sensor replay and
//! [`crate::Perception`] use it. [`crate::Nervous`] is a [`Skin`] of one patch with one slot,
//! the paper's fingertip. Every input check, the safe state on a fault and the class-IV
//! branch are written once, here.

use std::borrow::Borrow;

use nalgebra::{DMatrix, DVector, Vector3};

use crate::config::{ArnsConfig, ConfigError, InterpretationConfig, SpikingConfig, TissueConfig};
use crate::control::{ContactDrive, ControlInput, PainController};
use crate::interpretation::{
    PainClass, PainInterpreter, ReflexGraph, ThermalClass, ThermalMonitor,
};
use crate::nervous::{
    check_contact, check_robot_state, check_t_ac, check_touch, Fault, Output, RobotState,
};
use crate::spiking::{Channel, SpikeEncoder, SpikeState};
use crate::tissue::Tissue;

/// One tissue patch: its own tissue, spiking model and thresholds, and its contact pool.
#[derive(Debug, Clone, PartialEq)]
pub struct PatchSpec {
    /// Tissue of the patch.
    pub tissue: TissueConfig,
    /// Spiking model of the patch.
    pub spiking: SpikingConfig,
    /// Class thresholds of the patch.
    pub interpretation: InterpretationConfig,
    /// Contacts felt at once (≥ 1).
    pub max_contacts: usize,
}

impl PatchSpec {
    /// The patch of `robot`'s own tissue, spiking model and thresholds, with `max_contacts`
    /// slots (the paper's fingertip: 1).
    pub fn of(robot: &ArnsConfig, max_contacts: usize) -> Self {
        PatchSpec {
            tissue: robot.tissue.clone(),
            spiking: robot.spiking.clone(),
            interpretation: robot.interpretation.clone(),
            max_contacts,
        }
    }

    /// The configuration the patch's slots run with: `robot`'s, with the patch's tissue,
    /// spiking model and thresholds.
    pub fn config(&self, robot: &ArnsConfig) -> ArnsConfig {
        let mut cfg = robot.clone();
        cfg.tissue = self.tissue.clone();
        cfg.spiking = self.spiking.clone();
        cfg.interpretation = self.interpretation.clone();
        cfg
    }
}

/// One contact of a step.
#[derive(Debug, Clone, Copy)]
pub struct SkinContact<'a> {
    /// Index of its patch (the order of [`Skin::new`]'s patches).
    pub patch: usize,
    /// Identity of the contact while it lasts (the caller's choice, e.g. the touching geom).
    pub key: u64,
    /// Penetration depth δ ≥ 0, m.
    pub depth_m: f64,
    /// Object radius r_c > 0, m.
    pub object_radius_m: f64,
    /// Unit direction of the force on the robot (world).
    pub u_c: Vector3<f64>,
    /// 3×n translational Jacobian of the contact point.
    pub j_c: &'a DMatrix<f64>,
}

/// What a patch's slot felt in a step: the contact it holds and the stimulus it was stepped
/// with. Enough to feed the same contacts again ([`SkinPerception::sense`]) and get the same
/// slots, spikes and classes: held contacts keep their slot, new ones take the same free
/// slots in the same (deepest-first) order, and contacts that were not felt did not change
/// any slot.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Felt {
    /// The contact key reported into the slot this step (`None`: no contact reported).
    pub key: Option<u64>,
    /// Its penetration depth, m (0 without a contact).
    pub depth_m: f64,
    /// Its object radius, m (0 without a contact).
    pub object_radius_m: f64,
}

/// One slot of a patch's pool.
#[derive(Debug, Clone)]
pub struct Slot {
    encoder: SpikeEncoder,
    key: Option<u64>,
    seen: bool,
    in_contact: bool,
    depth_m: f64,
    radius_m: f64,
    s_prev: SpikeState,
    u_c: Vector3<f64>,
    j_c: DMatrix<f64>,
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

/// Contacts a patch could not feel because more than `max_contacts` touched it at once.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Overflow {
    /// Contacts not felt in the latest step.
    pub now: u32,
    /// Distinct contacts not felt since the start: a contact counts once for each unbroken
    /// run of steps in which it was reported and not felt.
    pub contacts: u64,
    /// Steps in which at least one contact was not felt.
    pub steps: u64,
}

/// A patch's state.
#[derive(Debug, Clone)]
pub struct Patch {
    tissue: Tissue,
    /// The patch's thresholds: a slot's instantaneous level (its memory is `graph`'s).
    levels: PainInterpreter,
    graph: ReflexGraph,
    slots: Vec<Slot>,
    overflow: Overflow,
    /// Keys not felt in the previous step and in this one (capacity kept across steps).
    unfelt: Vec<u64>,
    unfelt_now: Vec<u64>,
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
    n: usize,
    patches: Vec<Patch>,
    robot: ReflexGraph,
    thermal: ThermalMonitor,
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

/// The whole skin and its controller (see the module docs).
#[derive(Debug, Clone)]
pub struct Skin {
    perception: SkinPerception,
    controller: PainController,
    drives: usize,
    out: Output,
}

impl Skin {
    /// A quiet skin at rest holding `q_task` (its length is the joint count n; finite):
    /// `robot` gives the controller and the thermal channel (its tissue, spiking and
    /// thresholds are not used), `patches` the patches.
    pub fn new(
        robot: &ArnsConfig,
        patches: &[PatchSpec],
        q_task: &[f64],
        dt_s: f64,
    ) -> Result<Self, ConfigError> {
        let n = q_task.len();
        let perception = SkinPerception::new(robot, patches, n, dt_s)?;
        if let Some((j, v)) = q_task.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ConfigError::invalid(format!("q_task[{j}]"), v, "finite"));
        }
        let controller = PainController::new(robot, q_task, dt_s);
        let mut out = Output::at_rest(DVector::from_column_slice(q_task), controller.k_d().clone());
        out.patch_classes = vec![PainClass::I; patches.len()];
        out.overflow = vec![Overflow::default(); patches.len()];
        out.felt = vec![Felt::default(); patches.iter().map(|p| p.max_contacts).sum()];
        Ok(Skin {
            perception,
            controller,
            drives: 0,
            out,
        })
    }

    /// The perception part: patches, slots, classes.
    pub fn perception(&self) -> &SkinPerception {
        &self.perception
    }
    /// The patches, in [`Skin::new`]'s order.
    pub fn patches(&self) -> &[Patch] {
        self.perception.patches()
    }
    /// The robot class.
    pub fn class(&self) -> PainClass {
        self.perception.class()
    }
    /// The thermal class.
    pub fn thermal(&self) -> ThermalClass {
        self.perception.thermal()
    }
    /// The controller (q_d, K_d, τ_ff, τ).
    pub fn controller(&self) -> &PainController {
        &self.controller
    }
    /// Contacts patch `p` could not feel ([`Overflow`]; all zero for an unknown patch).
    pub fn overflow(&self, p: usize) -> Overflow {
        self.patches()
            .get(p)
            .map_or_else(Overflow::default, Patch::overflow)
    }
    /// Contacts handed to the controller in the last step.
    pub fn drives(&self) -> usize {
        self.drives
    }
    /// Joints saturated in the last step.
    pub fn saturated(&self) -> u32 {
        self.out.saturated
    }
    /// The input fault of the last step, if any.
    pub fn fault(&self) -> Option<Fault> {
        self.out.fault
    }
    /// The output of the latest step.
    pub fn output(&self) -> &Output {
        &self.out
    }

    /// Human reset (leaves class IV): every class back to I, the controller back at the
    /// task, thermal Normal. The slots' tissue/spiking memory is physical and kept.
    pub fn reset(&mut self) {
        self.perception.reset();
        self.controller.reset();
    }

    /// One control step: this step's contacts, the T_AC sample and the robot state. Returns
    /// the output (valid until the next call).
    ///
    /// # Safe state on faults
    /// Every input is checked before use ([`SkinPerception::check`], then the robot state:
    /// sizes and finiteness of q, q̇, τ_G and M). An invalid value yields `Output::fault =
    /// Some(..)` for that step, does not touch the spiking or adaptation state, **latches
    /// pain class IV** (a nervous system that cannot feel must not act; leave it with
    /// [`Skin::reset`]) and commands the passive torque τ = τ_G − D_IV q̇ with finite
    /// fallbacks (non-finite or missing τ_G,j / q̇_j count as 0). A mass matrix that is not
    /// SPD is the same fault. Torques are always finite and saturated.
    pub fn step<'c, I>(&mut self, contacts: I, t_ac_counts: f64, robot: &RobotState<'_>) -> &Output
    where
        I: IntoIterator,
        I::IntoIter: Clone,
        I::Item: Borrow<SkinContact<'c>>,
    {
        let contacts = contacts.into_iter();
        self.drives = 0;
        let fault = self
            .perception
            .check(contacts.clone(), t_ac_counts)
            .or_else(|| check_robot_state(self.perception.n, robot));
        if let Some(f) = fault {
            return self.safe_state(robot, f);
        }
        let recovered = self.controller.fully_recovered();
        let class = self.perception.sense(contacts, t_ac_counts, recovered);
        let done = if class == PainClass::IV {
            // M is not used by the passive law, but an invalid M is still reported.
            self.controller.check_mass(robot.mass).map(|()| {
                self.controller
                    .passive_torque(robot.qdot, robot.gravity_torque)
            })
        } else {
            self.drive(class, robot)
        };
        match done {
            Ok(saturated) => {
                self.out.saturated = saturated;
                self.out.fault = None;
                self.fill_output();
                &self.out
            }
            Err(_) => self.safe_state(robot, Fault::MassNotSpd),
        }
    }

    /// Below class IV: every slot in contact drives the controller.
    fn drive(
        &mut self,
        class: PainClass,
        robot: &RobotState<'_>,
    ) -> Result<u32, crate::control::NotSpd> {
        let drives = self
            .perception
            .patches
            .iter()
            .flat_map(|p| p.slots.iter())
            .filter(|s| s.in_contact)
            .map(|s| ContactDrive {
                s: s.encoder.state(),
                s_prev: s.s_prev,
                in_contact: true,
                u_c: s.u_c,
                j_c: &s.j_c,
            });
        self.drives = drives.clone().count();
        let inp = ControlInput {
            contacts: &[],
            class,
            thermal: self.perception.thermal(),
            thermal_entered: self.perception.thermal_entered(),
            q: robot.q,
            qdot: robot.qdot,
            mass: robot.mass,
            gravity: robot.gravity_torque,
        };
        let done = self.controller.step_with(&inp, drives);
        for slot in self
            .perception
            .patches
            .iter_mut()
            .flat_map(|p| p.slots.iter_mut())
        {
            slot.s_prev = slot.encoder.state();
        }
        done
    }

    /// The safe state (the module's one fault branch): class IV latched, passive torque.
    fn safe_state(&mut self, robot: &RobotState<'_>, fault: Fault) -> &Output {
        self.perception.force_severe();
        self.out.saturated = self
            .controller
            .passive_torque(robot.qdot, robot.gravity_torque);
        self.out.fault = Some(fault);
        self.fill_output();
        &self.out
    }

    fn fill_output(&mut self) {
        let o = &mut self.out;
        let c = &self.controller;
        o.q_d.copy_from(c.q_d());
        o.k_d.copy_from(c.k_d());
        o.tau_ff.copy_from(c.tau_ff());
        o.tau.copy_from(c.tau());
        o.pain = self.perception.class();
        o.thermal = self.perception.thermal();
        (o.spikes, o.r_eff) = self.perception.loudest();
        let patches = &self.perception.patches;
        for (c, p) in o.patch_classes.iter_mut().zip(patches) {
            *c = p.class();
        }
        for (v, p) in o.overflow.iter_mut().zip(patches) {
            *v = p.overflow;
        }
        for (f, s) in o.felt.iter_mut().zip(patches.iter().flat_map(|p| &p.slots)) {
            *f = s.felt();
        }
    }
}
