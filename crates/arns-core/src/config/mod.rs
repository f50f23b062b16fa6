//! Configuration of the whole aRNS (serde, SI units, validated once).
//!
//! Every struct uses `#[serde(deny_unknown_fields)]`; every field carries its SI unit in its
//! name or its doc. `Default` reproduces the paper (Sec. II-B tissue, Table II gains for the
//! LWR4+ experiment, Sec. IV-B thermal reflex); values the paper does not give are marked
//! *assumed* in their docs.
//!
//! [`ArnsConfig::validate`] checks everything once; its errors name the JSON path of the bad
//! value (`control.classes[1].k_q`, `tissue.layers[2].density_per_m3`), the value and what was
//! expected.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::spike_state::{Channel, SpikeState};

/// A configuration error: the JSON path of the offending value, the value, and what was
/// expected.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A value is out of its admissible range (not finite, not positive, not ordered, ...).
    #[error("{path}: got {value}, expected {expected}")]
    Invalid {
        /// JSON path of the value, e.g. `control.classes[1].k_q.p`.
        path: String,
        /// The offending value, printed.
        value: String,
        /// What was expected, e.g. `finite and > 0`.
        expected: String,
    },
    /// A per-joint array has the wrong length.
    #[error("{path}: got {got} values, expected 1 (scalar) or {expected} (one per joint)")]
    Length {
        /// JSON path of the array.
        path: String,
        /// Its length.
        got: usize,
        /// The number of joints.
        expected: usize,
    },
}

impl ConfigError {
    pub(crate) fn invalid(path: impl Into<String>, value: impl ToString, expected: &str) -> Self {
        ConfigError::Invalid {
            path: path.into(),
            value: value.to_string(),
            expected: expected.to_string(),
        }
    }

    /// The same error with its path prefixed by `prefix` (`patches[1]` + `tissue.…` →
    /// `patches[1].tissue.…`).
    pub fn within(self, prefix: &str) -> Self {
        match self {
            ConfigError::Invalid {
                path,
                value,
                expected,
            } => ConfigError::Invalid {
                path: format!("{prefix}.{path}"),
                value,
                expected,
            },
            ConfigError::Length {
                path,
                got,
                expected,
            } => ConfigError::Length {
                path: format!("{prefix}.{path}"),
                got,
                expected,
            },
        }
    }
}

/// A per-joint quantity: either one scalar for all joints or one value per joint.
///
/// JSON: `500.0` or `[176, 176, 100, 100, 100, 38, 38]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(untagged)]
pub enum PerJoint {
    /// Same value for every joint.
    Uniform(f64),
    /// One value per joint (length must equal the number of joints).
    Each(Vec<f64>),
}

impl PerJoint {
    /// Value for joint `j` (`Uniform` ignores `j`; `Each` must have been validated).
    pub fn get(&self, j: usize) -> f64 {
        match self {
            PerJoint::Uniform(v) => *v,
            PerJoint::Each(v) => v.get(j).copied().unwrap_or(f64::NAN),
        }
    }

    /// Checks the length against `n` and every value with `check`.
    pub(crate) fn validate(
        &self,
        path: &str,
        n: usize,
        expected: &str,
        check: impl Fn(f64) -> bool,
    ) -> Result<(), ConfigError> {
        match self {
            PerJoint::Uniform(v) => {
                if !check(*v) {
                    return Err(ConfigError::invalid(path, v, expected));
                }
            }
            PerJoint::Each(vs) => {
                if vs.len() != n {
                    return Err(ConfigError::Length {
                        path: path.to_string(),
                        got: vs.len(),
                        expected: n,
                    });
                }
                for (j, v) in vs.iter().enumerate() {
                    if !check(*v) {
                        return Err(ConfigError::invalid(format!("{path}[{j}]"), v, expected));
                    }
                }
            }
        }
        Ok(())
    }
}

/// One tissue layer (Sec. II-B, Fig. 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct LayerConfig {
    /// Layer thickness b_i in m.
    #[cfg_attr(feature = "schema", schemars(extend("exclusiveMinimum" = 0.0)))]
    pub thickness_m: f64,
    /// Young's modulus E_i in Pa.
    #[cfg_attr(feature = "schema", schemars(extend("exclusiveMinimum" = 0.0)))]
    pub youngs_modulus_pa: f64,
    /// Poisson ratio ν_i (dimensionless, in [0, 0.5)).
    #[cfg_attr(feature = "schema", schemars(range(min = 0.0), extend("exclusiveMaximum" = 0.5)))]
    pub poisson_ratio: f64,
    /// aRN density ρ_i in neurons per m³.
    #[cfg_attr(feature = "schema", schemars(extend("exclusiveMinimum" = 0.0)))]
    pub density_per_m3: f64,
}

/// The reading of Eq. (5), the effective penetration depth δ* of the stress spiking p(σ).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum EffectiveDepthReading {
    /// The paper's, layer by layer (as Eq. (6) sums them): for the layer i holding δ, with
    /// b_<i the depth above it, δ* = b_<i + min(c_e (δ − b_<i), b_i) — "c_e δ while
    /// δ ≤ b_i/2, then b_i" for c_e = 2. Continuous and non-decreasing, with a plateau in the
    /// deeper half of every layer (δ* = b1 for δ in [b1/2, b1]).
    #[default]
    PerLayer,
    /// δ* = min(c_e δ, b_t): one line through the whole tissue, no plateaus. Not the
    /// paper's: on (b1/2, b1] it gives 2δ where the paper gives b1. Kept for scenario files
    /// calibrated with it.
    LinearClamped,
}

/// The depth δ the aRNs of Eqs. (1)–(6) see, given the overlap α of the two bodies that a
/// contact solver (or a depth sensor) reports. ξ's Hertz energy (Eq. (8)) always uses α, since
/// the Hertz law F = (4/3) E* √R α^{3/2} is written for the overlap with both compliances.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum TissueDepth {
    /// δ = α, the whole overlap, as the paper does (its r_max ≈ 16 at 0.5 m/s fits this
    /// reading: 14.25 here).
    #[default]
    Overlap,
    /// δ = α c_t / (c_t + c_o), c = (1 − ν²)/E of the outer layer (t) and the object (o): the
    /// tissue's own share of the overlap when both bodies deform (half of it for the paper's
    /// equal polystyrene bodies, nearly all of it against a rigid object).
    ComplianceShare,
}

/// Nervous robot-tissue (Sec. II-B) and the Hertz contact used by ξ (Eq. (8)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct TissueConfig {
    /// The three layers, outermost first. Paper: b = 0.002, 0.004, 0.014 m; E = 50 MPa;
    /// ν = 0.25; ρ = 1e7, 1.05e7, 1.1e7 m⁻³. Densities must be non-decreasing with depth
    /// (ρ1 ≤ ρ2 ≤ ρ3; the paper's strict choice ρ1 < ρ2 < ρ3 is one admissible case).
    pub layers: [LayerConfig; 3],
    /// Effective-depth factor c_e of Eq. (5) (dimensionless, paper: ≈ 2).
    #[cfg_attr(feature = "schema", schemars(range(min = 1.0)))]
    pub effective_depth_factor: f64,
    /// How Eq. (5) is read; may be left out: `per_layer` (the paper's).
    #[serde(default)]
    pub effective_depth_reading: EffectiveDepthReading,
    /// Which depth stimulates the aRNs (r(δ), p(σ)); may be left out: `overlap`.
    #[serde(default)]
    pub tissue_depth: TissueDepth,
    /// Robot-side contact radius r_r in m for the Hertz radius R = r_r r_c / (r_r + r_c)
    /// (paper Sec. IV-A: 0.1 m). `null` means R = r_c (a flat robot surface).
    #[cfg_attr(feature = "schema", schemars(extend("exclusiveMinimum" = 0.0)))]
    pub robot_radius_m: Option<f64>,
    /// Young's modulus of the colliding object in Pa. Default *assumed*: the same polystyrene
    /// as the tissue, 50 MPa (the paper's 1-DoF object is a "1-shell" of unspecified material).
    #[cfg_attr(feature = "schema", schemars(extend("exclusiveMinimum" = 0.0)))]
    pub object_youngs_modulus_pa: f64,
    /// Poisson ratio of the colliding object. Default *assumed*: 0.25 (as the tissue).
    #[cfg_attr(feature = "schema", schemars(range(min = 0.0), extend("exclusiveMaximum" = 0.5)))]
    pub object_poisson_ratio: f64,
}

/// Spiking models (Sec. II-C).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct SpikingConfig {
    /// Growth factor a of Eq. (8) in 1/J (ξ̇ = a F(δ) δ̇, so ξ grows by a × the Hertz
    /// elastic energy gained). Not given in the paper; default *assumed* 5 J⁻¹: one 0.4 m/s
    /// impact of the Sec. IV-A rig (≈ 0.18 J) adds ≈ 1 to ξ.
    #[cfg_attr(feature = "schema", schemars(range(min = 0.0)))]
    pub xi_growth_per_j: f64,
    /// Decay factor ξ̇_r of Eq. (8) in 1/s² (ξ falls as ½ ξ̇_r (t − t_v)²). Not given in the
    /// paper; default *assumed* 2 s⁻²: ξ = 1 decays to 0 in 1 s.
    #[cfg_attr(feature = "schema", schemars(extend("exclusiveMinimum" = 0.0)))]
    pub xi_decay_per_s2: f64,
    /// Capacity of the ΔR stack of Eq. (10) (entries). At capacity, a new increment is merged
    /// into the top entry (see [`crate::spiking::DeltaRStack`]). Default 65 536.
    #[cfg_attr(feature = "schema", schemars(range(min = 2, max = 16_777_216)))]
    pub stack_capacity: usize,
}

/// Which rule combines the channels selected for switching.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum SwitchRule {
    /// A class is entered when ANY selected channel reaches its threshold (default; a single
    /// dangerous modality suffices).
    Any,
    /// A class is entered only when ALL selected channels reach their thresholds (the strict
    /// element-wise vector comparison).
    All,
}

/// Pain interpretation (Sec. II-D, III-D, Fig. 6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct InterpretationConfig {
    /// Thresholds s1, s2, s3 (spike counts per channel) for entering classes II, III, IV.
    /// Must be strictly ordered s1 < s2 < s3 on every channel selected for switching.
    /// Not given in the paper; defaults *assumed* on p: 5, 30, 120 (p(σ) at δ ≈ 0.4, 1.4 and
    /// 2.9 mm for r_c = 0.1 m); other channels 0 (unused).
    pub thresholds: [SpikeState; 3],
    /// Channels compared with the thresholds. Paper: "for evaluating when to switch ... the
    /// compressive stress spiking p(σ) is used" → default `["p"]`.
    #[cfg_attr(feature = "schema", schemars(length(min = 1)))]
    pub switch_channels: Vec<Channel>,
    /// How the selected channels combine (default `any`).
    pub switch_rule: SwitchRule,
}

/// Thermal pain class (Sec. IV-B).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct ThermalConfig {
    /// Threshold H on T_AC in BioTac counts (paper: 1920). Hot when T_AC > H.
    pub threshold_counts: f64,
    /// Retraction in every joint in rad (paper: 5° = 0.0873 rad).
    #[cfg_attr(feature = "schema", schemars(extend("exclusiveMinimum" = 0.0)))]
    pub retract_rad: f64,
    /// Speed of the retraction ramp in rad/s. Not given in the paper; *assumed* 0.35 rad/s
    /// (5° in 0.25 s).
    #[cfg_attr(feature = "schema", schemars(extend("exclusiveMinimum" = 0.0)))]
    pub retract_speed_rad_per_s: f64,
    /// Hold time in s with T_AC ≤ H before recovery starts (paper: 4 s). The timer restarts
    /// whenever T_AC is above H again.
    #[cfg_attr(feature = "schema", schemars(range(min = 0.0)))]
    pub hold_s: f64,
    /// Constant acceleration of the recovery ramp in rad/s². Not given; *assumed* 0.1 rad/s²
    /// (5° back in ≈ 1.3 s).
    #[cfg_attr(feature = "schema", schemars(extend("exclusiveMinimum" = 0.0)))]
    pub recovery_accel_rad_per_s2: f64,
    /// Retraction sign per joint (+1 or −1) used when no contact direction is available (no
    /// contact, or the joint does not move the contact point along u_c). Default +1.
    pub default_sign: PerJoint,
}

/// Gains of one pain class (Table I/II): q_d, K_d and τ_ff adaptation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct ClassGains {
    /// k_q of Eq. (17): f_v = (k_q·s) u_c; q̇_p = J_cᵀ f_v (rad/s per (m·count) for
    /// revolute joints; (m/s)/count for the 1-DoF rig where J_c = [1 0 0]ᵀ).
    pub k_q: SpikeState,
    /// q̈_r of Eq. (18): equilibrium recovery acceleration in rad/s² (m/s² on the 1-DoF rig).
    pub q_recovery_accel_rad_per_s2: PerJoint,
    /// k_K of Eq. (20): stiffness rate per count in Nm/(rad·s) (N/(m·s) on the 1-DoF rig).
    pub k_k: SpikeState,
    /// K̈_r of Eq. (20): stiffness relaxation acceleration in Nm/(rad·s²).
    pub k_relax_accel_nm_per_rad_s2: PerJoint,
    /// k_τ of Eq. (22): pain force per count in N (see [`k_tau_from_maxima`]).
    pub k_tau: SpikeState,
    /// τ̈_r of Eq. (23): pain torque recovery acceleration in Nm/s² (N/s² on the 1-DoF rig).
    pub tau_recovery_accel_nm_per_s2: PerJoint,
    /// Diagonal W of Eq. (24) in Nm/(rad·s); used only in class I (Table I: W = 0 in II, III).
    pub w_comp_nm_per_rad_s: PerJoint,
}

/// Pain-based impedance controller (Sec. III).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct ControlConfig {
    /// Reference stiffness K* (diagonal) in Nm/rad (paper Table II: 500).
    pub k_ref_nm_per_rad: PerJoint,
    /// Stiffness bound K_max ≥ K* in Nm/rad (Eq. (19)). Not given for the LWR4+; *assumed*
    /// 550 (the +10 % of the 1-DoF rig, 5000 → 5500 N/m).
    pub k_max_nm_per_rad: PerJoint,
    /// Damping ratio of D_ξ = diag(ζ) in Eq. (15) (paper: 1/√2).
    #[cfg_attr(feature = "schema", schemars(extend("exclusiveMinimum" = 0.0)))]
    pub damping_ratio: f64,
    /// Gains for classes I, II, III (index 0, 1, 2). Class I: all zero except W.
    pub classes: [ClassGains; 3],
    /// Constant damping D of class IV in Nm·s/rad (τ = τ_G − D q̇). *Assumed* 10.
    pub class_iv_damping_nm_s_per_rad: PerJoint,
    /// Torque saturation |τ_j| ≤ limit in Nm (LWR4+ A1/A2: 176 Nm; give an array per joint).
    pub torque_limit_nm: PerJoint,
}

/// The whole aRNS configuration. A section left out of the JSON takes its default (the
/// paper's values); inside a section every field must be given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields, default)]
pub struct ArnsConfig {
    /// Tissue (Sec. II-B).
    pub tissue: TissueConfig,
    /// Spiking (Sec. II-C).
    pub spiking: SpikingConfig,
    /// Pain interpretation (Sec. II-D).
    pub interpretation: InterpretationConfig,
    /// Thermal class (Sec. IV-B).
    pub thermal: ThermalConfig,
    /// Controller (Sec. III).
    pub control: ControlConfig,
}

impl Default for TissueConfig {
    fn default() -> Self {
        let layer = |b, rho| LayerConfig {
            thickness_m: b,
            youngs_modulus_pa: 50e6,
            poisson_ratio: 0.25,
            density_per_m3: rho,
        };
        TissueConfig {
            layers: [layer(0.002, 1e7), layer(0.004, 1.05e7), layer(0.014, 1.1e7)],
            effective_depth_factor: 2.0,
            effective_depth_reading: EffectiveDepthReading::PerLayer,
            tissue_depth: TissueDepth::Overlap,
            robot_radius_m: Some(0.1),
            object_youngs_modulus_pa: 50e6,
            object_poisson_ratio: 0.25,
        }
    }
}

impl Default for SpikingConfig {
    fn default() -> Self {
        SpikingConfig {
            xi_growth_per_j: 5.0,
            xi_decay_per_s2: 2.0,
            stack_capacity: 65_536,
        }
    }
}

impl Default for InterpretationConfig {
    fn default() -> Self {
        InterpretationConfig {
            thresholds: [
                SpikeState::from_channel(Channel::P, 5.0),
                SpikeState::from_channel(Channel::P, 30.0),
                SpikeState::from_channel(Channel::P, 120.0),
            ],
            switch_channels: vec![Channel::P],
            switch_rule: SwitchRule::Any,
        }
    }
}

impl Default for ThermalConfig {
    fn default() -> Self {
        ThermalConfig {
            threshold_counts: 1920.0,
            retract_rad: 5f64.to_radians(),
            retract_speed_rad_per_s: 0.35,
            hold_s: 4.0,
            recovery_accel_rad_per_s2: 0.1,
            default_sign: PerJoint::Uniform(1.0),
        }
    }
}

impl ClassGains {
    /// All-zero gains (class I of Table II), with the given W.
    pub fn zero(w_comp_nm_per_rad_s: f64) -> Self {
        ClassGains {
            k_q: SpikeState::ZERO,
            q_recovery_accel_rad_per_s2: PerJoint::Uniform(0.0),
            k_k: SpikeState::ZERO,
            k_relax_accel_nm_per_rad_s2: PerJoint::Uniform(0.0),
            k_tau: SpikeState::ZERO,
            tau_recovery_accel_nm_per_s2: PerJoint::Uniform(0.0),
            w_comp_nm_per_rad_s: PerJoint::Uniform(w_comp_nm_per_rad_s),
        }
    }
}

impl Default for ControlConfig {
    fn default() -> Self {
        // Table II (LWR4+ / BioTac): k_q acts on the stress channel, k_K on ξ.
        // τ_ff columns are not in Table II: *assumed* Eq. (25) with the Fig. 9 maxima
        // (r_max = 16, r_v,max = 2200 s⁻¹), f_p,max = 50 N (II) and 100 N (III), τ̈_r = 50.
        let k_tau = |f| k_tau_from_maxima(16.0, 2200.0, f);
        let class = |kq, qdd, kk, ftau| ClassGains {
            k_q: SpikeState::from_channel(Channel::P, kq),
            q_recovery_accel_rad_per_s2: PerJoint::Uniform(qdd),
            k_k: SpikeState::from_channel(Channel::Xi, kk),
            k_relax_accel_nm_per_rad_s2: PerJoint::Uniform(0.02),
            k_tau: k_tau(ftau),
            tau_recovery_accel_nm_per_s2: PerJoint::Uniform(50.0),
            w_comp_nm_per_rad_s: PerJoint::Uniform(0.0),
        };
        ControlConfig {
            k_ref_nm_per_rad: PerJoint::Uniform(500.0),
            k_max_nm_per_rad: PerJoint::Uniform(550.0),
            damping_ratio: std::f64::consts::FRAC_1_SQRT_2,
            classes: [
                // Class I: Table II zero gains; W *assumed* 0 (the paper requires W > 0 in
                // class I but gives no value; set it per scenario).
                ClassGains::zero(0.0),
                class(0.05, 1e-5, 60.0, 50.0),
                class(0.075, 5e-6, 80.0, 100.0),
            ],
            class_iv_damping_nm_s_per_rad: PerJoint::Uniform(10.0),
            torque_limit_nm: PerJoint::Uniform(176.0),
        }
    }
}

/// Eq. (25): k_τ = [0, f_p,max / (2 r_max), f_p,max / (2 r_v,max), 0], so r(δ) and r_v each
/// contribute half of the maximal pain force f_p,max (N) at their maxima (counts, counts/s).
pub fn k_tau_from_maxima(r_max: f64, r_v_max: f64, f_p_max_n: f64) -> SpikeState {
    let mut k = SpikeState::ZERO;
    k[Channel::R] = f_p_max_n / (2.0 * r_max);
    k[Channel::Rv] = f_p_max_n / (2.0 * r_v_max);
    k
}

/// The most joints a configuration may have: the largest n the controller's √M solver
/// supports ([`crate::control::MAX_SQRT_N`] is this number).
pub const MAX_JOINTS: usize = 64;

mod validate;
