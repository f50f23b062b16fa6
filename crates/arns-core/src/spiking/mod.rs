//! Spiking models (Sec. II-C): the aRN finite-state machine, the ΔR stack with its effective
//! firing count r_eff (Eqs. (9)–(11), Algorithm 1), the velocity spiking r_v (Eq. (3)), the
//! repetitiveness ξ (Eqs. (7)–(8)), and the generalized pain spiking state s (Eq. (14)).
//!
//! # Phase convention (t_s = t_r = T_s)
//! Steps are counted k = 0, 1, 2, … from construction. aRNs first stimulated at step k fire at
//! k, k+2, k+4, … while stimulated (Sec. II-C3: "fire at k, pause at k+1, fire again at k+2").
//! A released aRN is silent for at least one step, after which its FSM is Idle or Rest, so a
//! re-stimulation makes it fire at once: it re-enters the stack with the phase of the step it
//! was re-stimulated at.
//!
//! # Fractional neurons
//! r(δ) is real-valued. Each positive increment Δr_i of Eq. (9) is a *packet* of aRNs that
//! share one FSM (they were stimulated at the same step); packets are released last-in first
//! (Algorithm 1), a partly released packet keeps its remainder. [`mod@reference`] simulates
//! exactly this with one explicit FSM per packet, without a stack.

use crate::config::SpikingConfig;
pub use crate::spike_state::{Channel, SpikeState};
use crate::tissue::Tissue;

/// State of one artificial Robot Neuron (Fig. 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArnState {
    /// Not stimulated, silent (r_i = 0).
    Idle,
    /// Firing (r_i = 1) for t_s.
    Firing,
    /// Refractory (r_i = 0) for t_r, regardless of the stimulus.
    Rest,
}

/// The aRN finite-state machine of Fig. 4, discretized: t_s and t_r are whole steps (≥ 1).
///
/// Per step with stimulus `act`: Idle → Firing if act; Firing stays t_s steps then → Rest;
/// Rest stays t_r steps then → Firing if act, else Idle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArnFsm {
    state: ArnState,
    remaining: u32,
    t_s_steps: u32,
    t_r_steps: u32,
}

impl ArnFsm {
    /// A new idle aRN with firing time `t_s_steps` and refractory time `t_r_steps` (each at
    /// least 1 step; 0 is raised to 1).
    pub fn new(t_s_steps: u32, t_r_steps: u32) -> Self {
        ArnFsm {
            state: ArnState::Idle,
            remaining: 0,
            t_s_steps: t_s_steps.max(1),
            t_r_steps: t_r_steps.max(1),
        }
    }

    /// Current state.
    pub fn state(&self) -> ArnState {
        self.state
    }

    /// Advances one step with stimulus `act`; returns r_i (true = firing in this step).
    pub fn step(&mut self, act: bool) -> bool {
        match self.state {
            ArnState::Firing if self.remaining > 0 => self.remaining -= 1,
            ArnState::Firing => {
                self.state = ArnState::Rest;
                self.remaining = self.t_r_steps - 1;
            }
            ArnState::Rest if self.remaining > 0 => self.remaining -= 1,
            ArnState::Rest | ArnState::Idle => {
                if act {
                    self.state = ArnState::Firing;
                    self.remaining = self.t_s_steps - 1;
                } else {
                    self.state = ArnState::Idle;
                }
            }
        }
        self.state == ArnState::Firing
    }
}

/// The stacked increments ΔR of Eq. (10) with running per-phase sums, so that r_eff of
/// Eq. (11) costs O(1) amortized per step, independent of the contact length.
///
/// Each entry stores the cumulative count at its top (`hi`, so Δr_i = hi_i − hi_{i−1}) and
/// its phase (parity of the step it was pushed at). Eq. (11) sums the entries of the current
/// step's parity; we keep both sums up to date on every push/pop. Algorithm 1 (firing
/// reduction) pops entries while c = r(δ_k) − lo_top ≤ 0 and then sets the top to r(δ_k);
/// every entry is pushed once and popped once, hence O(1) amortized.
///
/// **Capacity**: storage is preallocated to `stack_capacity` entries. When full, a new
/// increment is merged into the top entry: exact if the top has the same phase, otherwise an
/// approximation (the new aRNs fire in the top's phase; error in r_eff at most that
/// increment). Such approximate merges are counted ([`DeltaRStack::approximate_merges`]).
#[derive(Debug)]
pub struct DeltaRStack {
    hi: Vec<f64>,
    phase: Vec<u8>,
    sums: [f64; 2],
    capacity: usize,
    approximate_merges: u64,
}

impl Clone for DeltaRStack {
    /// Clones with the full preallocated capacity (a derived clone would shrink it to the
    /// length and allocate again on the next push).
    fn clone(&self) -> Self {
        let mut hi = Vec::with_capacity(self.capacity);
        hi.extend_from_slice(&self.hi);
        let mut phase = Vec::with_capacity(self.capacity);
        phase.extend_from_slice(&self.phase);
        DeltaRStack {
            hi,
            phase,
            sums: self.sums,
            capacity: self.capacity,
            approximate_merges: self.approximate_merges,
        }
    }
}

impl DeltaRStack {
    /// An empty stack with room for `capacity` entries (at least 1).
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.max(1);
        DeltaRStack {
            hi: Vec::with_capacity(capacity),
            phase: Vec::with_capacity(capacity),
            sums: [0.0; 2],
            capacity,
            approximate_merges: 0,
        }
    }

    /// Number of entries l.
    pub fn len(&self) -> usize {
        self.hi.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.hi.is_empty()
    }

    /// Total stimulated count (top of the stack), r(δ) as last seen.
    pub fn total(&self) -> f64 {
        self.hi.last().copied().unwrap_or(0.0)
    }

    /// Entries bottom to top as (Δr_i, phase) pairs, phase = parity of the push step.
    pub fn entries(&self) -> impl Iterator<Item = (f64, u8)> + '_ {
        self.hi.iter().enumerate().map(move |(i, &h)| {
            let lo = if i == 0 { 0.0 } else { self.hi[i - 1] };
            (h - lo, self.phase[i])
        })
    }

    /// Merges at capacity that changed a phase (see the type doc).
    pub fn approximate_merges(&self) -> u64 {
        self.approximate_merges
    }

    fn lo_top(&self) -> f64 {
        let l = self.hi.len();
        if l >= 2 {
            self.hi[l - 2]
        } else {
            0.0
        }
    }

    /// Empties the stack.
    pub fn clear(&mut self) {
        self.hi.clear();
        self.phase.clear();
        self.sums = [0.0; 2];
    }

    /// Updates with the stimulated count `r` (= r(δ_k) ≥ 0) at step `k` and returns r_eff(k),
    /// the number of aRNs firing at step k (Eq. (11)), clamped to [0, r].
    pub fn update(&mut self, r: f64, k: u64) -> f64 {
        let parity = (k & 1) as usize;
        let r = if r.is_finite() { r.max(0.0) } else { 0.0 };
        let top = self.total();
        if r > top {
            // Eq. (9)–(10): push the positive increment Δr = r − top.
            let inc = r - top;
            if self.hi.len() < self.capacity {
                self.hi.push(r);
                self.phase.push(parity as u8);
                self.sums[parity] += inc;
            } else {
                let l = self.hi.len() - 1;
                let ph = self.phase[l] as usize;
                if ph != parity {
                    self.approximate_merges += 1;
                }
                self.hi[l] = r;
                self.sums[ph] += inc;
            }
        } else if r < top {
            // Algorithm 1: c = Δr_l + Δr⁻ = r − lo_top; pop while c ≤ 0, then Δr_l = c.
            while !self.hi.is_empty() && r - self.lo_top() <= 0.0 {
                let l = self.hi.len() - 1;
                let amount = self.hi[l] - self.lo_top();
                self.sums[self.phase[l] as usize] -= amount;
                self.hi.pop();
                self.phase.pop();
            }
            if let Some(l) = self.hi.len().checked_sub(1) {
                let released = self.hi[l] - r;
                self.sums[self.phase[l] as usize] -= released;
                self.hi[l] = r;
            } else {
                self.sums = [0.0; 2];
            }
        }
        self.sums[parity].clamp(0.0, r)
    }
}

/// Repetitiveness ξ (Eqs. (7)–(8)).
///
/// Growth (δ̇ > 0): ξ̇ = a F(δ) δ̇, integrated exactly over a step as a (W(δ_k) − W(δ_{k−1}))
/// with W the Hertz energy. Decay (δ̇ ≤ 0, ξ > 0): ξ̇ = −∫_{t_v} ξ̇_r dt = −ξ̇_r (t − t_v), i.e.
/// ξ(t) = ξ(t_v) − ½ ξ̇_r (t − t_v)², clamped at 0; t_v is the last sample at which δ was
/// still rising, so the j-th non-rising step after it gives ξ_v − ½ ξ̇_r (j T_s)².
#[derive(Debug, Clone, PartialEq)]
pub struct Repetitiveness {
    xi: f64,
    xi_at_tv: f64,
    steps_since_tv: u64,
    growth_per_j: f64,
    decay_per_s2: f64,
    dt_s: f64,
}

impl Repetitiveness {
    /// ξ = 0 with growth a (1/J), decay ξ̇_r (1/s²) and step T_s (s).
    pub fn new(growth_per_j: f64, decay_per_s2: f64, dt_s: f64) -> Self {
        Repetitiveness {
            xi: 0.0,
            xi_at_tv: 0.0,
            steps_since_tv: 0,
            growth_per_j,
            decay_per_s2,
            dt_s,
        }
    }

    /// Current ξ ≥ 0.
    pub fn value(&self) -> f64 {
        self.xi
    }

    /// One step: `rising` = δ_k > δ_{k−1}; `energy_gain_j` = W(δ_k) − W(δ_{k−1}).
    pub fn step(&mut self, rising: bool, energy_gain_j: f64) -> f64 {
        if rising {
            self.xi += self.growth_per_j * energy_gain_j.max(0.0);
            self.xi_at_tv = self.xi;
            self.steps_since_tv = 0;
        } else if self.xi > 0.0 {
            self.steps_since_tv = self.steps_since_tv.saturating_add(1);
            let t = self.steps_since_tv as f64 * self.dt_s;
            self.xi = (self.xi_at_tv - 0.5 * self.decay_per_s2 * t * t).max(0.0);
        }
        self.xi
    }
}

/// The spike encoder: tissue counts → s = [p, r, r_v, ξ] and r_eff, one step at a time.
#[derive(Debug, Clone)]
pub struct SpikeEncoder {
    stack: DeltaRStack,
    xi: Repetitiveness,
    prev_depth_m: f64,
    prev_r: f64,
    prev_energy_j: f64,
    k: u64,
    dt_s: f64,
    state: SpikeState,
    r_eff: f64,
}

impl SpikeEncoder {
    /// A quiet encoder (no contact) with step T_s = `dt_s`.
    pub fn new(cfg: &SpikingConfig, dt_s: f64) -> Self {
        SpikeEncoder {
            stack: DeltaRStack::new(cfg.stack_capacity),
            xi: Repetitiveness::new(cfg.xi_growth_per_j, cfg.xi_decay_per_s2, dt_s),
            prev_depth_m: 0.0,
            prev_r: 0.0,
            prev_energy_j: 0.0,
            k: 0,
            dt_s,
            state: SpikeState::ZERO,
            r_eff: 0.0,
        }
    }

    /// Advances one step T_s with a validated depth (≥ 0, finite) and object radius (> 0).
    pub fn step(&mut self, tissue: &Tissue, depth_m: f64, object_radius_m: f64) -> SpikeState {
        // `depth_m` is the overlap of the two bodies; the aRNs see the tissue's depth of it,
        // the Hertz energy of ξ the overlap itself.
        let tissue_depth = tissue.tissue_depth_m(depth_m);
        let r = tissue.depth_count(tissue_depth, object_radius_m);
        let p = tissue.stress_count(tissue_depth, object_radius_m);
        // Eq. (3), discrete: r_v = |r_k − r_{k−1}| / T_s.
        let r_v = (r - self.prev_r).abs() / self.dt_s;
        let energy = tissue.hertz_energy_j(depth_m, object_radius_m);
        let rising = depth_m > self.prev_depth_m;
        let xi = self.xi.step(rising, energy - self.prev_energy_j);
        self.r_eff = self.stack.update(r, self.k);
        self.prev_depth_m = depth_m;
        self.prev_r = r;
        self.prev_energy_j = energy;
        self.k = self.k.wrapping_add(1);
        self.state = SpikeState::new([p, r, r_v, xi]);
        self.state
    }

    /// Latest s.
    pub fn state(&self) -> SpikeState {
        self.state
    }

    /// Latest r_eff (aRNs of the depth type firing in the latest step, Eq. (11)).
    pub fn r_eff(&self) -> f64 {
        self.r_eff
    }

    /// The ΔR stack (for inspection).
    pub fn stack(&self) -> &DeltaRStack {
        &self.stack
    }
}

pub mod reference {
    //! Explicit per-neuron simulator (tests only need it, but it is public so that others
    //! can check against it). Neuron space [0, ∞) is partitioned into packets (intervals),
    //! each with its own [`ArnFsm`] (t_s = t_r = 1 step); a neuron at position x is
    //! stimulated at step k iff x < r(δ_k) (last stimulated = highest position = first
    //! released). r_eff = total size of the firing packets. No stack, no parity sums.

    use super::ArnFsm;

    /// One packet of neurons [lo, hi) sharing an FSM.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Packet {
        /// Lower bound (neuron count).
        pub lo: f64,
        /// Upper bound (neuron count).
        pub hi: f64,
        /// The packet's FSM.
        pub fsm: ArnFsm,
    }

    /// The explicit simulator.
    #[derive(Debug, Clone, Default)]
    pub struct PerNeuronSim {
        packets: Vec<Packet>,
    }

    impl PerNeuronSim {
        /// Empty neuron space (all idle).
        pub fn new() -> Self {
            Self::default()
        }

        /// One step with r = r(δ_k); returns the firing count r_eff(k).
        pub fn step(&mut self, r: f64) -> f64 {
            let r = r.max(0.0);
            let mut next = Vec::with_capacity(self.packets.len() + 2);
            let mut covered = 0.0_f64;
            for p in &self.packets {
                covered = covered.max(p.hi);
                if p.hi <= r {
                    next.push((*p, true));
                } else if p.lo >= r {
                    next.push((*p, false));
                } else {
                    next.push((Packet { hi: r, ..*p }, true));
                    next.push((Packet { lo: r, ..*p }, false));
                }
            }
            if r > covered {
                next.push((
                    Packet {
                        lo: covered,
                        hi: r,
                        fsm: ArnFsm::new(1, 1),
                    },
                    true,
                ));
            }
            let mut firing = 0.0;
            self.packets.clear();
            for (mut p, act) in next {
                if p.fsm.step(act) {
                    firing += p.hi - p.lo;
                }
                // Merge neighbours in identical FSM state to keep the list short.
                match self.packets.last_mut() {
                    Some(last) if last.fsm == p.fsm && last.hi == p.lo => last.hi = p.hi,
                    _ => self.packets.push(p),
                }
            }
            firing
        }
    }
}
