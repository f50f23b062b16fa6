//! The virtual nervous robot-tissue (Sec. II-B, Fig. 3): how many aRNs a penetration
//! stimulates, and the Hertz contact force used by the repetitiveness spiking.
//!
//! Three layers of thickness b1, b2, b3 (outermost first, b12 = b1 + b2, b_t = b1 + b2 + b3)
//! with aRN densities ρ1 ≤ ρ2 ≤ ρ3.
//!
//! Reading choices (documented, tested):
//! - **Eq. (2) beyond the object radius**: d² = 2 r_c Δδ − Δδ² peaks at Δδ = r_c and would
//!   *decrease* deeper; the cylinder radius cannot exceed the object radius, so for
//!   Δδ ≥ r_c we use d² = r_c². This keeps r(δ) monotone for small objects and changes
//!   nothing for the paper's r_c = 0.1 m (Δδ ≤ 14 mm).
//! - **Which depth** ([`TissueDepth`]): by default the aRNs see the whole overlap α of the two
//!   bodies, as the paper's r_max ≈ 16 implies; `compliance_share` gives them the tissue's
//!   share α c_t/(c_t + c_o), c = (1 − ν²)/E. ξ's Hertz energy always uses α.
//! - **Depth beyond the tissue**: there are no aRNs below b_t, so r(δ) = r(b_t) for δ ≥ b_t;
//!   the Hertz force/energy (used only by ξ) are likewise evaluated at min(δ, b_t), which also
//!   keeps them finite for absurd depths.
//! - **Eq. (5)** ([`EffectiveDepthReading`]): read layer by layer, as Eq. (6) sums the
//!   layers: for the layer i holding δ, δ* = b_<i + min(c_e (δ − b_<i), b_i), i.e. the
//!   paper's "c_e δ while δ ≤ b_i/2, then b_i" (c_e = 2) in every layer. Continuous (at
//!   δ = b_<i both sides give b_<i because c_e ≥ 1) and non-decreasing, with a plateau over
//!   the deeper part of every layer, so p(σ) = r(b1) for every δ in [b1/2, b1]. The reading
//!   δ* = min(c_e δ, b_t) is kept as `linear_clamped` for files calibrated with it (it is not
//!   the paper's: on (b1/2, b1] it gives 2δ; p at 4.5 mm, r_c = 0.1 m: 189.6 against 128.3).
//! - **Eq. (4)**: its third case uses V_3 (the paper's V_2 is a typo), so p(σ) = r(δ*).

use crate::config::{EffectiveDepthReading, TissueConfig, TissueDepth};

/// The nervous robot-tissue, built from a validated [`TissueConfig`].
#[derive(Debug, Clone, PartialEq)]
pub struct Tissue {
    thickness_m: [f64; 3],
    density_per_m3: [f64; 3],
    effective_depth_factor: f64,
    effective_depth_reading: EffectiveDepthReading,
    /// δ = share · α ([`TissueDepth`]).
    depth_share: f64,
    robot_radius_m: Option<f64>,
    effective_modulus_pa: f64,
}

impl Tissue {
    /// Builds the tissue model (the config must have been validated).
    pub fn new(cfg: &TissueConfig) -> Self {
        let l1 = &cfg.layers[0];
        // Hertz effective modulus, tissue side = outermost layer (the one in contact):
        // 1/E* = (1 − ν1²)/E1 + (1 − ν2²)/E2.
        let c_t = (1.0 - l1.poisson_ratio * l1.poisson_ratio) / l1.youngs_modulus_pa;
        let c_o = (1.0 - cfg.object_poisson_ratio * cfg.object_poisson_ratio)
            / cfg.object_youngs_modulus_pa;
        let inv = c_t + c_o;
        let depth_share = match cfg.tissue_depth {
            TissueDepth::Overlap => 1.0,
            TissueDepth::ComplianceShare => c_t / (c_t + c_o),
        };
        Tissue {
            thickness_m: [
                cfg.layers[0].thickness_m,
                cfg.layers[1].thickness_m,
                cfg.layers[2].thickness_m,
            ],
            density_per_m3: [
                cfg.layers[0].density_per_m3,
                cfg.layers[1].density_per_m3,
                cfg.layers[2].density_per_m3,
            ],
            effective_depth_factor: cfg.effective_depth_factor,
            effective_depth_reading: cfg.effective_depth_reading,
            depth_share,
            robot_radius_m: cfg.robot_radius_m,
            effective_modulus_pa: 1.0 / inv,
        }
    }

    /// The depth the aRNs see for an overlap `overlap_m` of the two bodies ([`TissueDepth`]),
    /// m: the overlap itself, or the tissue's compliance share of it.
    pub fn tissue_depth_m(&self, overlap_m: f64) -> f64 {
        if self.depth_share == 1.0 {
            overlap_m
        } else {
            self.depth_share * overlap_m
        }
    }

    /// Total thickness b_t = b1 + b2 + b3 in m.
    pub fn total_thickness_m(&self) -> f64 {
        self.thickness_m.iter().sum()
    }

    /// Instantaneous effective volume of one layer, Eq. (2) (and Eq. (6) for δ*):
    /// V = Δδ π d², d² = 2 r_c Δδ − Δδ² (d² = r_c² once Δδ ≥ r_c, see module doc). m³.
    pub fn layer_volume_m3(delta_in_layer_m: f64, object_radius_m: f64) -> f64 {
        let dd = delta_in_layer_m.max(0.0);
        let d2 = if dd >= object_radius_m {
            object_radius_m * object_radius_m
        } else {
            2.0 * object_radius_m * dd - dd * dd
        };
        dd * std::f64::consts::PI * d2
    }

    /// Layered count shared by Eq. (1) and Eq. (4): Σ_i V_i(Δδ_i) ρ_i with Δδ_i the part of
    /// `depth` inside layer i. Continuous at b1 and b12 by construction (r(b1), r(b12) terms).
    fn layered_count(&self, depth_m: f64, object_radius_m: f64) -> f64 {
        let mut start = 0.0;
        let mut count = 0.0;
        for i in 0..3 {
            let dd = (depth_m - start).clamp(0.0, self.thickness_m[i]);
            if dd <= 0.0 {
                break;
            }
            count += Self::layer_volume_m3(dd, object_radius_m) * self.density_per_m3[i];
            start += self.thickness_m[i];
        }
        count
    }

    /// Number of stimulated aRNs r(δ), Eq. (1) with Eq. (2) (real-valued count).
    pub fn depth_count(&self, depth_m: f64, object_radius_m: f64) -> f64 {
        self.layered_count(depth_m, object_radius_m)
    }

    /// Effective penetration depth δ* of Eq. (5), m (see the module doc and
    /// [`EffectiveDepthReading`]).
    pub fn effective_depth_m(&self, depth_m: f64) -> f64 {
        let d = depth_m.max(0.0);
        let c_e = self.effective_depth_factor;
        match self.effective_depth_reading {
            EffectiveDepthReading::LinearClamped => (c_e * d).min(self.total_thickness_m()),
            EffectiveDepthReading::PerLayer => {
                // The layer holding δ (the deepest one for δ beyond the tissue), and the depth
                // b_<i above it.
                let [b1, b2, b3] = self.thickness_m;
                let (above, b) = if d <= b1 {
                    (0.0, b1)
                } else if d <= b1 + b2 {
                    (b1, b2)
                } else {
                    (b1 + b2, b3)
                };
                above + (c_e * (d - above)).min(b)
            }
        }
    }

    /// Compressive-stress spiking p(σ), Eq. (4) (V_2 → V_3 fixed) with Eq. (6): r(δ*).
    pub fn stress_count(&self, depth_m: f64, object_radius_m: f64) -> f64 {
        self.layered_count(self.effective_depth_m(depth_m), object_radius_m)
    }

    /// Hertz effective modulus E* in Pa: 1/E* = (1 − ν_t²)/E_t + (1 − ν_o²)/E_o with the
    /// outermost tissue layer (t) and the object (o).
    pub fn effective_modulus_pa(&self) -> f64 {
        self.effective_modulus_pa
    }

    /// Hertz radius R = r_r r_c / (r_r + r_c) in m, or r_c when the robot radius is `None`.
    pub fn hertz_radius_m(&self, object_radius_m: f64) -> f64 {
        match self.robot_radius_m {
            Some(rr) => rr * object_radius_m / (rr + object_radius_m),
            None => object_radius_m,
        }
    }

    /// Hertz contact force F(δ) = (4/3) E* √R δ^{3/2} in N (used in Eq. (8)); δ ≤ b_t.
    pub fn hertz_force_n(&self, depth_m: f64, object_radius_m: f64) -> f64 {
        let d = depth_m.clamp(0.0, self.total_thickness_m());
        4.0 / 3.0
            * self.effective_modulus_pa
            * self.hertz_radius_m(object_radius_m).sqrt()
            * d
            * d.sqrt()
    }

    /// Hertz elastic energy W(δ) = ∫₀^δ F = (8/15) E* √R δ^{5/2} in J. The discrete ξ growth
    /// of Eq. (8) integrates a F(δ) δ̇ exactly as a (W(δ_k) − W(δ_{k−1})).
    pub fn hertz_energy_j(&self, depth_m: f64, object_radius_m: f64) -> f64 {
        let d = depth_m.clamp(0.0, self.total_thickness_m());
        8.0 / 15.0
            * self.effective_modulus_pa
            * self.hertz_radius_m(object_radius_m).sqrt()
            * d
            * d
            * d.sqrt()
    }
}
