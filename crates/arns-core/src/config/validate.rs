//! Validation of an [`ArnsConfig`]: every value checked once, errors naming the JSON path,
//! the value and what was expected.

use super::*;

fn finite_pos(v: f64) -> bool {
    v.is_finite() && v > 0.0
}
fn finite_nonneg(v: f64) -> bool {
    v.is_finite() && v >= 0.0
}
fn check(path: &str, v: f64, ok: bool, expected: &str) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        Err(ConfigError::invalid(path, v, expected))
    }
}
fn check_state(
    path: &str,
    s: &SpikeState,
    ok: impl Fn(f64) -> bool,
    expected: &str,
) -> Result<(), ConfigError> {
    for &c in Channel::ALL {
        let v = s[c];
        if !ok(v) {
            return Err(ConfigError::invalid(
                format!("{path}.{}", c.name()),
                v,
                expected,
            ));
        }
    }
    Ok(())
}

impl ArnsConfig {
    /// Validates every value for a robot with `n_joints` joints.
    ///
    /// Errors name the JSON path, the value and the expectation.
    pub fn validate(&self, n_joints: usize) -> Result<(), ConfigError> {
        if n_joints == 0 {
            return Err(ConfigError::invalid("n_joints", 0, ">= 1"));
        }
        // √M's fixed-size kernels (control/spd_sqrt.rs) go up to MAX_N joints.
        if n_joints > super::MAX_JOINTS {
            return Err(ConfigError::invalid(
                "n_joints",
                n_joints,
                "<= 64 (the largest mass matrix the damping law's square root supports)",
            ));
        }
        let n = n_joints;
        self.validate_tissue()?;
        self.validate_spiking()?;
        self.validate_interpretation()?;
        self.validate_thermal(n)?;
        self.validate_control(n)?;
        Ok(())
    }

    /// The tissue section.
    fn validate_tissue(&self) -> Result<(), ConfigError> {
        // Tissue.
        let t = &self.tissue;
        for (i, l) in t.layers.iter().enumerate() {
            let p = format!("tissue.layers[{i}]");
            check(
                &format!("{p}.thickness_m"),
                l.thickness_m,
                finite_pos(l.thickness_m),
                "finite and > 0",
            )?;
            check(
                &format!("{p}.youngs_modulus_pa"),
                l.youngs_modulus_pa,
                finite_pos(l.youngs_modulus_pa),
                "finite and > 0",
            )?;
            check(
                &format!("{p}.poisson_ratio"),
                l.poisson_ratio,
                l.poisson_ratio.is_finite() && (0.0..0.5).contains(&l.poisson_ratio),
                "in [0, 0.5)",
            )?;
            check(
                &format!("{p}.density_per_m3"),
                l.density_per_m3,
                finite_pos(l.density_per_m3),
                "finite and > 0",
            )?;
            if i > 0 && l.density_per_m3 < t.layers[i - 1].density_per_m3 {
                return Err(ConfigError::invalid(
                    format!("{p}.density_per_m3"),
                    l.density_per_m3,
                    &format!(
                        ">= tissue.layers[{}].density_per_m3 = {} (densities non-decreasing with depth)",
                        i - 1,
                        t.layers[i - 1].density_per_m3
                    ),
                ));
            }
        }
        check(
            "tissue.effective_depth_factor",
            t.effective_depth_factor,
            t.effective_depth_factor.is_finite() && t.effective_depth_factor >= 1.0,
            "finite and >= 1",
        )?;
        if let Some(r) = t.robot_radius_m {
            check(
                "tissue.robot_radius_m",
                r,
                finite_pos(r),
                "finite and > 0, or null",
            )?;
        }
        check(
            "tissue.object_youngs_modulus_pa",
            t.object_youngs_modulus_pa,
            finite_pos(t.object_youngs_modulus_pa),
            "finite and > 0",
        )?;
        check(
            "tissue.object_poisson_ratio",
            t.object_poisson_ratio,
            t.object_poisson_ratio.is_finite() && (0.0..0.5).contains(&t.object_poisson_ratio),
            "in [0, 0.5)",
        )?;
        Ok(())
    }

    /// The spiking section.
    fn validate_spiking(&self) -> Result<(), ConfigError> {
        // Spiking.
        let s = &self.spiking;
        check(
            "spiking.xi_growth_per_j",
            s.xi_growth_per_j,
            finite_nonneg(s.xi_growth_per_j),
            "finite and >= 0",
        )?;
        check(
            "spiking.xi_decay_per_s2",
            s.xi_decay_per_s2,
            finite_pos(s.xi_decay_per_s2),
            "finite and > 0",
        )?;
        if !(2..=(1 << 24)).contains(&s.stack_capacity) {
            return Err(ConfigError::invalid(
                "spiking.stack_capacity",
                s.stack_capacity,
                "in [2, 16777216]",
            ));
        }
        Ok(())
    }

    /// The interpretation section.
    fn validate_interpretation(&self) -> Result<(), ConfigError> {
        // Interpretation.
        let it = &self.interpretation;
        for (i, th) in it.thresholds.iter().enumerate() {
            check_state(
                &format!("interpretation.thresholds[{i}]"),
                th,
                finite_nonneg,
                "finite and >= 0",
            )?;
        }
        if it.switch_channels.is_empty() {
            return Err(ConfigError::invalid(
                "interpretation.switch_channels",
                "[]",
                "at least one channel",
            ));
        }
        for &c in &it.switch_channels {
            let [a, b, d] = [
                it.thresholds[0][c],
                it.thresholds[1][c],
                it.thresholds[2][c],
            ];
            if a <= 0.0 {
                return Err(ConfigError::invalid(
                    format!("interpretation.thresholds[0].{}", c.name()),
                    a,
                    "> 0 on a switching channel (else class II at rest)",
                ));
            }
            if b <= a {
                return Err(ConfigError::invalid(
                    format!("interpretation.thresholds[1].{}", c.name()),
                    b,
                    &format!("> thresholds[0].{} = {a} (s1 < s2 < s3)", c.name()),
                ));
            }
            if d <= b {
                return Err(ConfigError::invalid(
                    format!("interpretation.thresholds[2].{}", c.name()),
                    d,
                    &format!("> thresholds[1].{} = {b} (s1 < s2 < s3)", c.name()),
                ));
            }
        }
        Ok(())
    }

    /// The thermal section.
    fn validate_thermal(&self, n: usize) -> Result<(), ConfigError> {
        // Thermal.
        let th = &self.thermal;
        check(
            "thermal.threshold_counts",
            th.threshold_counts,
            th.threshold_counts.is_finite(),
            "finite",
        )?;
        for (name, v) in [
            ("retract_rad", th.retract_rad),
            ("retract_speed_rad_per_s", th.retract_speed_rad_per_s),
            ("recovery_accel_rad_per_s2", th.recovery_accel_rad_per_s2),
        ] {
            check(
                &format!("thermal.{name}"),
                v,
                finite_pos(v),
                "finite and > 0",
            )?;
        }
        check(
            "thermal.hold_s",
            th.hold_s,
            finite_nonneg(th.hold_s),
            "finite and >= 0",
        )?;
        th.default_sign
            .validate("thermal.default_sign", n, "+1 or -1", |v| {
                v == 1.0 || v == -1.0
            })?;
        Ok(())
    }

    /// The control section, for `n` joints.
    fn validate_control(&self, n: usize) -> Result<(), ConfigError> {
        // Control.
        let c = &self.control;
        c.k_ref_nm_per_rad
            .validate("control.k_ref_nm_per_rad", n, "finite and > 0", finite_pos)?;
        c.k_max_nm_per_rad
            .validate("control.k_max_nm_per_rad", n, "finite and > 0", finite_pos)?;
        for j in 0..n {
            let (k, kmax) = (c.k_ref_nm_per_rad.get(j), c.k_max_nm_per_rad.get(j));
            if kmax < k {
                return Err(ConfigError::invalid(
                    format!("control.k_max_nm_per_rad[{j}]"),
                    kmax,
                    &format!(">= control.k_ref_nm_per_rad[{j}] = {k}"),
                ));
            }
        }
        check(
            "control.damping_ratio",
            c.damping_ratio,
            finite_pos(c.damping_ratio),
            "finite and > 0",
        )?;
        for (i, g) in c.classes.iter().enumerate() {
            let p = format!("control.classes[{i}]");
            check_state(
                &format!("{p}.k_q"),
                &g.k_q,
                finite_nonneg,
                "finite and >= 0",
            )?;
            check_state(
                &format!("{p}.k_k"),
                &g.k_k,
                finite_nonneg,
                "finite and >= 0",
            )?;
            check_state(
                &format!("{p}.k_tau"),
                &g.k_tau,
                finite_nonneg,
                "finite and >= 0",
            )?;
            // Recovery accelerations of classes II and III must be > 0, else the adaptation
            // never returns and the class never goes back to I.
            let (rec_ok, rec_exp): (fn(f64) -> bool, &str) = if i == 0 {
                (finite_nonneg, "finite and >= 0")
            } else {
                (finite_pos, "finite and > 0 (else no recovery)")
            };
            g.q_recovery_accel_rad_per_s2.validate(
                &format!("{p}.q_recovery_accel_rad_per_s2"),
                n,
                rec_exp,
                rec_ok,
            )?;
            g.k_relax_accel_nm_per_rad_s2.validate(
                &format!("{p}.k_relax_accel_nm_per_rad_s2"),
                n,
                rec_exp,
                rec_ok,
            )?;
            g.tau_recovery_accel_nm_per_s2.validate(
                &format!("{p}.tau_recovery_accel_nm_per_s2"),
                n,
                rec_exp,
                rec_ok,
            )?;
            g.w_comp_nm_per_rad_s.validate(
                &format!("{p}.w_comp_nm_per_rad_s"),
                n,
                "finite and >= 0",
                finite_nonneg,
            )?;
        }
        c.class_iv_damping_nm_s_per_rad.validate(
            "control.class_iv_damping_nm_s_per_rad",
            n,
            "finite and > 0",
            finite_pos,
        )?;
        c.torque_limit_nm
            .validate("control.torque_limit_nm", n, "finite and > 0", finite_pos)?;
        Ok(())
    }
}
