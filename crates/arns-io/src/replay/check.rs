//! The value checks of a stimulus, shared by the CSV reader and by in-memory columns (the
//! Python binding's arrays): each returns the message that follows the position (line or
//! row) and the column in the error.

use super::DT_TOLERANCE_S;

/// δ ≥ 0 (finiteness is checked before).
pub fn check_depth(depth_m: f64) -> Result<(), String> {
    if depth_m < 0.0 {
        return Err(format!(
            "{depth_m} m is negative, expected a penetration depth >= 0 m"
        ));
    }
    Ok(())
}

/// r_c > 0 (finiteness is checked before).
pub fn check_radius(radius_m: f64) -> Result<(), String> {
    if radius_m <= 0.0 {
        return Err(format!("{radius_m} m, expected an object radius > 0 m"));
    }
    Ok(())
}

/// A finite value (the message for a non-finite number given as a number, not as text).
pub fn check_finite(value: f64) -> Result<(), String> {
    if !value.is_finite() {
        return Err(format!("{value} is not finite, expected a finite number"));
    }
    Ok(())
}

/// Strictly increasing times at the uniform step T_s = t₁ − t₀ (within [`DT_TOLERANCE_S`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct TimeCheck {
    prev_t: Option<f64>,
    dt_s: Option<f64>,
}

impl TimeCheck {
    /// The step T_s, once two times have been checked.
    pub fn dt_s(&self) -> Option<f64> {
        self.dt_s
    }

    /// Checks the next time `t` (s) and records it.
    pub fn check(&mut self, t: f64) -> Result<(), String> {
        if let Some(prev) = self.prev_t {
            if t <= prev {
                return Err(format!(
                    "t = {t} s is not after the previous t = {prev} s, expected strictly increasing times"
                ));
            }
            let step = t - prev;
            match self.dt_s {
                None => self.dt_s = Some(step),
                Some(dt) => {
                    if (step - dt).abs() > DT_TOLERANCE_S {
                        return Err(format!(
                            "t = {t} s is {step} s after the previous t = {prev} s, expected the uniform step T_s = t[1] − t[0] = {dt} s (within {DT_TOLERANCE_S} s)"
                        ));
                    }
                }
            }
        }
        self.prev_t = Some(t);
        Ok(())
    }
}
