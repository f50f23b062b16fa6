//! One full `Nervous::step` for 7 joints in contact (SPD M, J_c given), fresh (after 10
//! contact steps) and after 100 000 contact steps, to show the O(1) per-step cost; then with
//! M changing every step (√M recomputed), slowly and (worst case) arbitrarily.
//!
//! Run: `cargo bench -p arns-core --bench step` (≈ 20 s).

use arns_core::{ArnsConfig, Nervous, RobotState, Stimulus};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::{DMatrix, Vector3};
use std::time::{Duration, Instant};

const N: usize = 7;

fn mass() -> DMatrix<f64> {
    let b = DMatrix::from_fn(N, N, |i, j| ((i * 7 + j * 3) % 11) as f64 * 0.05 - 0.2);
    &b.transpose() * &b + DMatrix::identity(N, N) * 0.3
}

fn jacobian() -> DMatrix<f64> {
    DMatrix::from_fn(3, N, |i, j| ((i + 2 * j) % 5) as f64 * 0.1 - 0.2)
}

/// Depth of contact step k: slowly deepening with a small oscillation (non-monotone, so the
/// ΔR stack both grows and is popped), always in contact.
fn depth(k: usize) -> f64 {
    8e-4 + 5e-9 * k as f64 + 2e-6 * (0.3 * k as f64).sin()
}

struct Scene {
    m: DMatrix<f64>,
    jc: DMatrix<f64>,
    q: [f64; N],
    qd: [f64; N],
    g: [f64; N],
}

impl Scene {
    fn new() -> Self {
        Scene {
            m: mass(),
            jc: jacobian(),
            q: [0.01, 0.52, 0.0, -0.87, 0.0, 0.17, 0.0],
            qd: [0.01; N],
            g: [0.0, 20.0, 0.0, -5.0, 0.0, 0.5, 0.0],
        }
    }
    fn step(&self, a: &mut Nervous, k: usize) -> f64 {
        let stim = Stimulus {
            depth_m: depth(k),
            object_radius_m: 0.1,
            t_ac_counts: 1800.0,
            u_c: Vector3::new(0.0, 0.6, 0.8),
            contact_jacobian: &self.jc,
            in_contact: true,
        };
        let rs = RobotState {
            q: &self.q,
            qdot: &self.qd,
            mass: &self.m,
            gravity_torque: &self.g,
        };
        a.step(&stim, &rs).tau[0]
    }
}

fn warmed(scene: &Scene, steps: usize) -> Nervous {
    let q_task = [0.0, 0.52, 0.0, -0.87, 0.0, 0.17, 0.0];
    let mut a = Nervous::new(&ArnsConfig::default(), N, &q_task, 1e-3).expect("valid config");
    for k in 0..steps {
        scene.step(&mut a, k);
    }
    a
}

fn bench(c: &mut Criterion) {
    let scene = Scene::new();
    let mut g = c.benchmark_group("nervous_step_7dof_in_contact");
    for steps in [10usize, 100_000] {
        let base = warmed(&scene, steps);
        eprintln!(
            "after {steps} contact steps: class {:?}, ΔR stack length {}",
            base.output().pain,
            base.encoder().stack().len()
        );
        // Time only `step` calls; every 1000 steps restart from a clone of the warmed state
        // (untimed), so the measured state stays within [steps, steps + 1000) contact steps.
        g.bench_function(format!("after_{steps}_steps"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut done = 0;
                while done < iters {
                    let chunk = (iters - done).min(1000);
                    let mut a = base.clone();
                    let t0 = Instant::now();
                    for i in 0..chunk as usize {
                        black_box(scene.step(&mut a, steps + i));
                    }
                    total += t0.elapsed();
                    done += chunk;
                }
                total
            })
        });
    }
    // M changes every step: M(0,0) ramps by 1e-4 per step (≈ 3e-5 relative, faster than the
    // LWR4+'s 90th percentile in finger-press, 1.4e-5) and jumps back every 100 steps, so
    // √M takes the Newton path with refinement iterations and a basis refresh every ≈ 10
    // steps.
    let mut a = warmed(&scene, 10);
    let mut k = 10;
    let mut moving = Scene::new();
    g.bench_function("mass_changes_every_step", |b| {
        b.iter(|| {
            k += 1;
            moving.m[(0, 0)] = scene.m[(0, 0)] + 1e-4 * (k % 100) as f64;
            black_box(moving.step(&mut a, k))
        })
    });
    // Worst case: M alternates between two unrelated matrices, so every step refreshes the
    // basis (warm-started Jacobi from the other matrix's eigenvectors).
    let mut a = warmed(&scene, 10);
    let mut k = 10;
    let mut other = Scene::new();
    other.m = {
        let b = DMatrix::from_fn(N, N, |i, j| ((i * 5 + j * 2) % 7) as f64 * 0.07 - 0.2);
        &b.transpose() * &b + DMatrix::identity(N, N) * 0.2
    };
    g.bench_function("mass_unrelated_every_step", |b| {
        b.iter(|| {
            k += 1;
            let sc = if k % 2 == 0 { &scene } else { &other };
            black_box(sc.step(&mut a, k))
        })
    });
    eprintln!(
        "√M work in the last case: {:?}",
        a.controller().mass_sqrt_stats()
    );
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_secs(1)).sample_size(50);
    targets = bench
}
criterion_main!(benches);
