//! Scripted scenario events acting on the simulation between steps.
//!
//! Mocap motions use a cosine (zero end-velocity) profile
//! p(t) = p0 + (p1 − p0)·(1 − cos(π τ))/2, τ = (t − t0)/T.

use std::collections::HashMap;
use std::sync::Arc;

use mujoco::{Data, Model, ObjType};

use crate::scenario::{resolve_name, Action, Scenario, ScenarioError};

/// An event resolved against the model.
#[derive(Debug, Clone)]
enum Resolved {
    Move {
        mocap: usize,
        to: [f64; 3],
        duration_s: f64,
    },
    Press {
        mocap: usize,
        to: [f64; 3],
        approach_s: f64,
        hold_s: f64,
        release_s: f64,
    },
    Launch {
        dof: usize,
        velocity: f64,
    },
    LaunchFrom {
        qpos: usize,
        dof: usize,
        position: f64,
        velocity: f64,
    },
    Temperature {
        body: usize,
        celsius: f64,
    },
    Reset,
    Note,
}

/// Most waypoints of a motion (`press`: start, contact, end of hold, back).
const MAX_KNOTS: usize = 4;

/// Piecewise cosine trajectory of one mocap body: waypoints (time, position), fixed storage so
/// starting a motion allocates nothing.
#[derive(Debug, Clone)]
struct Motion {
    mocap: usize,
    knot_buf: [(f64, [f64; 3]); MAX_KNOTS],
    len: usize,
}

impl Motion {
    fn new(mocap: usize, knots: &[(f64, [f64; 3])]) -> Self {
        let mut knot_buf = [(0.0, [0.0; 3]); MAX_KNOTS];
        knot_buf[..knots.len()].copy_from_slice(knots);
        Motion {
            mocap,
            knot_buf,
            len: knots.len(),
        }
    }

    fn knots(&self) -> &[(f64, [f64; 3])] {
        &self.knot_buf[..self.len]
    }

    fn at(&self, t: f64) -> [f64; 3] {
        let knots = self.knots();
        let first = knots[0];
        if t <= first.0 {
            return first.1;
        }
        for w in knots.windows(2) {
            let ((t0, p0), (t1, p1)) = (w[0], w[1]);
            if t <= t1 {
                let span = t1 - t0;
                let s = if span > 0.0 {
                    (1.0 - (std::f64::consts::PI * (t - t0) / span).cos()) / 2.0
                } else {
                    1.0
                };
                return [
                    p0[0] + (p1[0] - p0[0]) * s,
                    p0[1] + (p1[1] - p0[1]) * s,
                    p0[2] + (p1[2] - p0[2]) * s,
                ];
            }
        }
        knots[knots.len() - 1].1
    }

    fn end(&self) -> f64 {
        self.knots()[self.len - 1].0
    }
}

/// What the loop must do after applying this step's events. Make it with
/// [`Script::fired`] so that its label list never grows during a run.
#[derive(Debug, Default)]
pub struct Fired {
    /// Labels of the events that fired (for the event log; shared, cloning allocates nothing).
    pub labels: Vec<Arc<str>>,
    /// A human reset of the nervous system was requested.
    pub reset: bool,
}

/// The event engine.
#[derive(Debug)]
pub struct Script {
    events: Vec<(f64, Resolved, Arc<str>)>,
    next: usize,
    motions: Vec<Motion>,
    temperature: HashMap<usize, f64>,
}

impl Script {
    /// Resolve names against the model; events are kept in time order (stable).
    pub fn new(scenario: &Scenario, model: &Model, file: &str) -> Result<Self, ScenarioError> {
        let mocap_of = |i: usize, field: &str, body: &str| -> Result<usize, ScenarioError> {
            let path = format!("events[{i}].action.{field}.body");
            let b = resolve_name(model, ObjType::Body, body, file, &path)?;
            model.body_mocap(b).ok_or_else(|| {
                ScenarioError::new(file, &path, format!("body \"{body}\" is not a mocap body"))
            })
        };
        let mut events = Vec::with_capacity(scenario.events.len());
        for (i, ev) in scenario.events.iter().enumerate() {
            let r = match &ev.action {
                Action::MoveMocap {
                    body,
                    to_m,
                    duration_s,
                } => Resolved::Move {
                    mocap: mocap_of(i, "move_mocap", body)?,
                    to: *to_m,
                    duration_s: *duration_s,
                },
                Action::Press {
                    body,
                    to_m,
                    approach_s,
                    hold_s,
                    release_s,
                } => Resolved::Press {
                    mocap: mocap_of(i, "press", body)?,
                    to: *to_m,
                    approach_s: *approach_s,
                    hold_s: *hold_s,
                    release_s: *release_s,
                },
                Action::SetJointVelocity { joint, velocity } => {
                    let j = resolve_name(
                        model,
                        ObjType::Joint,
                        joint,
                        file,
                        format!("events[{i}].action.set_joint_velocity.joint"),
                    )?;
                    Resolved::Launch {
                        dof: model.jnt_dofadr(j),
                        velocity: *velocity,
                    }
                }
                Action::Launch {
                    joint,
                    position,
                    velocity,
                } => {
                    let j = resolve_name(
                        model,
                        ObjType::Joint,
                        joint,
                        file,
                        format!("events[{i}].action.launch.joint"),
                    )?;
                    Resolved::LaunchFrom {
                        qpos: model.jnt_qposadr(j),
                        dof: model.jnt_dofadr(j),
                        position: *position,
                        velocity: *velocity,
                    }
                }
                Action::SetTemperature { body, celsius } => {
                    let b = resolve_name(
                        model,
                        ObjType::Body,
                        body,
                        file,
                        format!("events[{i}].action.set_temperature.body"),
                    )?;
                    Resolved::Temperature {
                        body: b,
                        celsius: *celsius,
                    }
                }
                Action::Reset => Resolved::Reset,
                Action::Note { .. } => Resolved::Note,
            };
            events.push((ev.at_s, r, Arc::from(ev.action.label())));
        }
        events.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Room for every motion and temperature the script can start, so `apply` never
        // allocates.
        let count = |f: fn(&Resolved) -> bool| events.iter().filter(|(_, r, _)| f(r)).count();
        let motions = count(|r| matches!(r, Resolved::Move { .. } | Resolved::Press { .. }));
        let temperatures = count(|r| matches!(r, Resolved::Temperature { .. }));
        Ok(Self {
            events,
            next: 0,
            motions: Vec::with_capacity(motions),
            temperature: HashMap::with_capacity(temperatures),
        })
    }

    /// A [`Fired`] with room for every label of this script.
    pub fn fired(&self) -> Fired {
        Fired {
            labels: Vec::with_capacity(self.events.len()),
            reset: false,
        }
    }

    /// Temperature of a body, if a scenario event set one.
    pub fn temperature_of(&self, body: usize) -> Option<f64> {
        self.temperature.get(&body).copied()
    }

    /// Apply events due at time `t_s` (those with at_s ≤ t_s + dt/2) and advance motions.
    pub fn apply(&mut self, t_s: f64, dt_s: f64, data: &mut Data, fired: &mut Fired) {
        fired.labels.clear();
        fired.reset = false;
        while self.next < self.events.len() && self.events[self.next].0 <= t_s + 0.5 * dt_s {
            let (_, r, label) = &self.events[self.next];
            fired.labels.push(label.clone());
            match *r {
                Resolved::Move {
                    mocap,
                    to,
                    duration_s,
                } => {
                    let from = mocap_pos(data, mocap);
                    self.start_motion(Motion::new(mocap, &[(t_s, from), (t_s + duration_s, to)]));
                }
                Resolved::Press {
                    mocap,
                    to,
                    approach_s,
                    hold_s,
                    release_s,
                } => {
                    let from = mocap_pos(data, mocap);
                    let t1 = t_s + approach_s;
                    let t2 = t1 + hold_s;
                    self.start_motion(Motion::new(
                        mocap,
                        &[(t_s, from), (t1, to), (t2, to), (t2 + release_s, from)],
                    ));
                }
                Resolved::Launch { dof, velocity } => data.qvel_mut()[dof] = velocity,
                Resolved::LaunchFrom {
                    qpos,
                    dof,
                    position,
                    velocity,
                } => {
                    data.qpos_mut()[qpos] = position;
                    data.qvel_mut()[dof] = velocity;
                }
                Resolved::Temperature { body, celsius } => {
                    self.temperature.insert(body, celsius);
                }
                Resolved::Reset => fired.reset = true,
                Resolved::Note => {}
            }
            self.next += 1;
        }
        for m in &self.motions {
            let p = m.at(t_s);
            data.mocap_pos_mut()[3 * m.mocap..3 * m.mocap + 3].copy_from_slice(&p);
        }
        self.motions.retain(|m| m.end() > t_s);
    }

    fn start_motion(&mut self, m: Motion) {
        // A new motion of the same body replaces the old one.
        self.motions.retain(|o| o.mocap != m.mocap);
        self.motions.push(m);
    }
}

fn mocap_pos(data: &Data, mocap: usize) -> [f64; 3] {
    let p = &data.mocap_pos()[3 * mocap..3 * mocap + 3];
    [p[0], p[1], p[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cosine_motion_hits_waypoints_and_midpoint() {
        let m = Motion::new(
            0,
            &[
                (1.0, [0.0; 3]),
                (3.0, [2.0, 0.0, -4.0]),
                (4.0, [2.0, 0.0, -4.0]),
            ],
        );
        assert_eq!(m.at(0.0), [0.0; 3]);
        assert_eq!(m.at(1.0), [0.0; 3]);
        let mid = m.at(2.0);
        assert!((mid[0] - 1.0).abs() < 1e-12 && (mid[2] + 2.0).abs() < 1e-12);
        assert_eq!(m.at(3.5), [2.0, 0.0, -4.0]);
        assert_eq!(m.at(9.0), [2.0, 0.0, -4.0]);
    }
}
