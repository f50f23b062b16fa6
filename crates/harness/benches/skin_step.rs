//! Cost of a whole-arm-skin step against the bare MuJoCo step of the same scene and script,
//! in the steps where two contacts are active (`two-contacts`: three patches, the finger on
//! the fingertip and the ball on the forearm pad).
//!
//! (a) bare: the scenario's script, `mj_step1`, a fixed PD + bias control, `mj_step2`
//!     (as `benches/loop.rs`);
//! (b) the full `Simulation::step`: script, `mj_step1`, skin sensing (one stimulus per patch
//!     and touching body, J_c, M, τ_G), `Skin::step` (every slot of 2 + 4 + 4), `mj_step2`,
//!     per-contact forces, the step record.
//!
//! A first run finds the longest stretch of steps in which the skin feels exactly two
//! contacts. Both loops then run the whole scenario and call their `*_in_window` function
//! (identical to the other) for those steps only, so callgrind's inclusive count of that
//! function is the cost of the two-contact steps alone:
//!
//! ```sh
//! cargo bench -p harness --bench skin_step --no-run
//! valgrind --tool=callgrind --callgrind-out-file=/tmp/skin.cg \
//!     $CARGO_TARGET_DIR/release/deps/skin_step-* --bench
//! callgrind_annotate --inclusive=yes /tmp/skin.cg | grep in_window
//! ```
//!
//! The bench prints the window and the wall-clock ratio; the instruction ratio is the
//! figure quoted in docs/skin.md. Without `--bench` (under `cargo test --all-targets`) it
//! only checks that the window exists.

use std::hint::black_box;
use std::time::Instant;

#[path = "../tests/common/mod.rs"]
mod common;

#[path = "bare/mod.rs"]
mod bare;

use bare::Bare;
use harness::prepare::Prepared;
use harness::Simulation;

/// The longest run of consecutive steps with exactly two skin contacts: (first, count).
fn two_contact_window(prep: &Prepared) -> (u64, u64) {
    let mut sim = Simulation::new(prep).expect("simulation");
    let (mut best, mut start, mut len) = ((0, 0), 0, 0);
    for k in 0..prep.scenario.steps() {
        sim.step().expect("step");
        if sim.contacts().len() == 2 {
            if len == 0 {
                start = k;
            }
            len += 1;
            if len > best.1 {
                best = (start, len);
            }
        } else {
            len = 0;
        }
    }
    best
}

#[inline(never)]
fn bare_in_window(b: &mut Bare, t: f64, dt: f64) -> usize {
    b.step(t, dt);
    b.data().contacts().count()
}

#[inline(never)]
fn bare_outside(b: &mut Bare, t: f64, dt: f64) {
    b.step(t, dt);
}

#[inline(never)]
fn skin_in_window(sim: &mut Simulation) -> usize {
    black_box(sim.step().expect("step").record.tau[0]);
    sim.contacts().len()
}

#[inline(never)]
fn skin_outside(sim: &mut Simulation) {
    black_box(sim.step().expect("step").record.tau[0]);
}

/// (a) over the whole script; returns (seconds in the window, MuJoCo contacts summed there).
fn bare(prep: &Prepared, window: (u64, u64)) -> (f64, usize) {
    let dt = prep.scenario.timestep_s;
    let mut b = Bare::new(prep);
    let (mut secs, mut contacts) = (0.0, 0);
    for k in 0..prep.scenario.steps() {
        let t = k as f64 * dt;
        if (window.0..window.0 + window.1).contains(&k) {
            let t0 = Instant::now();
            contacts += bare_in_window(&mut b, t, dt);
            secs += t0.elapsed().as_secs_f64();
        } else {
            bare_outside(&mut b, t, dt);
        }
    }
    (secs, contacts)
}

/// (b) over the whole script; returns (seconds in the window, skin contacts summed there).
fn skin(prep: &Prepared, window: (u64, u64)) -> (f64, usize) {
    let mut sim = Simulation::new(prep).expect("simulation");
    let (mut secs, mut contacts) = (0.0, 0);
    for k in 0..prep.scenario.steps() {
        if (window.0..window.0 + window.1).contains(&k) {
            let t0 = Instant::now();
            contacts += skin_in_window(&mut sim);
            secs += t0.elapsed().as_secs_f64();
        } else {
            skin_outside(&mut sim);
        }
    }
    (secs, contacts)
}

fn main() {
    let bench = std::env::args().any(|a| a == "--bench");
    let prep = common::prepared("two-contacts", None);
    let window = two_contact_window(&prep);
    let dt = prep.scenario.timestep_s;
    assert!(
        window.1 >= 20,
        "two-contacts has {} steps with two skin contacts",
        window.1
    );
    println!(
        "two-contacts: two skin contacts in steps {}..{} (t {:.3}–{:.3} s, {} steps)",
        window.0,
        window.0 + window.1,
        window.0 as f64 * dt,
        (window.0 + window.1) as f64 * dt,
        window.1
    );
    if !bench {
        return;
    }
    let (ta, ca) = bare(&prep, window);
    let (tb, cb) = skin(&prep, window);
    println!(
        "window: bare {:.2} µs/step ({:.2} MuJoCo contacts/step), skin {:.2} µs/step ({:.2} skin contacts/step), wall ratio {:.3}",
        ta / window.1 as f64 * 1e6,
        ca as f64 / window.1 as f64,
        tb / window.1 as f64 * 1e6,
        cb as f64 / window.1 as f64,
        tb / ta
    );
}
