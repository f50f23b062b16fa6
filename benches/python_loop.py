#!/usr/bin/env python3
"""Benchmark: the nervous system in a Python robot loop, the `arns` wheel vs a pure-Python
port of `Nervous::step` (benches/nervous_py.py).

1. The loop: examples/python/lwr4_upstream_mujoco.py's finger press (PyPI mujoco, 24 000
   steps of 1 ms), once with the wheel's `Nervous.step` and once with the port, alternating,
   `--reps` times each; µs per step of each part (MuJoCo: script, mj_step1, mj_step2;
   sensing: M, τ_G, contacts, J_c, T_AC, force; nervous system: the `step` call) and the
   overall ratio (median loop time of the port ÷ the wheel's).
2. The call overhead: `Nervous.step` on the inputs of crates/arns-core/benches/step.rs (7
   joints in contact, preallocated arrays, restarted every 1000 steps from a copy of the
   state after 10 steps, as the criterion bench `after_10_steps` does), µs per call, minus
   the loop's own cost (setting the depth), minus criterion's median time of the Rust step
   on the same inputs, read from
   $CARGO_TARGET_DIR/criterion/nervous_step_7dof_in_contact/after_10_steps/new/estimates.json
   (run `cargo bench -p arns-core --bench step` first; without it only the call is timed).

Usage: python benches/python_loop.py [--reps N] [--calls N] [--only loop|overhead]   (in the venv of
scripts/test-python.sh, or any with the wheel, mujoco and numpy)
"""

import argparse
import json
import math
import os
import statistics
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "examples", "python"))
sys.path.insert(0, os.path.join(ROOT, "benches"))

import arns  # noqa: E402
import lwr4_upstream_mujoco as ex  # noqa: E402
import mujoco  # noqa: E402
import nervous_py  # noqa: E402

N = 7


def port_controller(sc, q_task):
    full = arns.Config(sc["arns"]).to_dict()
    return nervous_py.Nervous(full, len(q_task), sc["timestep_s"], q_task)


def loop_bench(reps):
    sc, m = ex.load()
    parts = {"wheel": [], "port": []}
    results = {}
    for _ in range(reps):
        for name, ctrl in (("wheel", None), ("port", port_controller)):
            t0 = time.perf_counter()
            tr, tm = ex.run(sc, m, ctrl, timing=True)
            tm["total"] = time.perf_counter() - t0
            parts[name].append(tm)
            results[name] = tr
    same = ex.transitions(results["wheel"]["t"], results["wheel"]["pain_class"]) == \
        ex.transitions(results["port"]["t"], results["port"]["pain_class"])
    steps = parts["wheel"][0]["steps"]
    med = {name: {k: statistics.median(r[k] for r in runs) / steps * 1e6
                  for k in ("mujoco", "sensing", "nervous", "total")}
           for name, runs in parts.items()}
    print(f"finger-press loop, PyPI mujoco {mujoco.__version__}, numpy {np.__version__}, "
          f"python {sys.version.split()[0]}: {steps} steps, median of {reps} runs each")
    print(f"{'µs per step':<16}{'MuJoCo':>9}{'sensing':>9}{'nervous':>9}{'loop':>9}")
    for name in ("wheel", "port"):
        r = med[name]
        print(f"{name:<16}{r['mujoco']:>9.2f}{r['sensing']:>9.2f}{r['nervous']:>9.2f}{r['total']:>9.2f}")
    print(f"port ÷ wheel: nervous system {med['port']['nervous'] / med['wheel']['nervous']:.1f}×, "
          f"whole loop {med['port']['total'] / med['wheel']['total']:.2f}× "
          f"(same pain-class transitions: {same})")
    return med


def bench_inputs():
    """crates/arns-core/benches/step.rs's Scene."""
    b = np.array([[((i * 7 + j * 3) % 11) * 0.05 - 0.2 for j in range(N)] for i in range(N)])
    mass = b.T @ b + np.eye(N) * 0.3
    jc = np.array([[((i + 2 * j) % 5) * 0.1 - 0.2 for j in range(N)] for i in range(3)])
    q = np.array([0.01, 0.52, 0.0, -0.87, 0.0, 0.17, 0.0])
    return mass, jc, q, np.full(N, 0.01), np.array([0.0, 20.0, 0.0, -5.0, 0.0, 0.5, 0.0])


def depth(k):
    return 8e-4 + 5e-9 * k + 2e-6 * math.sin(0.3 * k)


def criterion_ns():
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    path = os.path.join(target, "criterion", "nervous_step_7dof_in_contact", "after_10_steps",
                        "new", "estimates.json")
    if not os.path.exists(path):
        return None, path
    return json.load(open(path))["median"]["point_estimate"], path


def overhead_bench(calls):
    mass, jc, q, qd, g = bench_inputs()
    q_task = np.array([0.0, 0.52, 0.0, -0.87, 0.0, 0.17, 0.0])
    base = arns.Nervous(arns.Config(), N, 1e-3, q_task)
    c = arns.Contact(0.0, 0.1, np.array([0.0, 0.6, 0.8]), jc, True, 1800.0)
    cs = [c]
    for k in range(10):
        c.depth = depth(k)
        base.step(cs, q, qd, mass, g)
    depths = [depth(10 + i) for i in range(1000)]
    clock = time.perf_counter

    def timed(with_step):
        total, done = 0.0, 0
        while done < calls:
            a = base.copy()
            step = a.step
            t0 = clock()
            if with_step:
                for d in depths:
                    c.depth = d
                    step(cs, q, qd, mass, g)
            else:
                for d in depths:
                    c.depth = d
            total += clock() - t0
            done += len(depths)
        return total / done * 1e6

    rounds = [(timed(True), timed(False)) for _ in range(5)]
    call_us = statistics.median(r[0] for r in rounds)
    loop_us = statistics.median(r[1] for r in rounds)
    rust_ns, path = criterion_ns()
    print(f"\nNervous.step call (7 joints in contact, preallocated arrays, {calls} calls x 5): "
          f"{call_us:.3f} µs per call incl. the loop, loop alone {loop_us:.3f} µs")
    if rust_ns is None:
        print(f"no criterion result at {path}: run `cargo bench -p arns-core --bench step`")
        return
    over = call_us - loop_us - rust_ns / 1e3
    print(f"criterion after_10_steps (Rust step, same inputs): {rust_ns / 1e3:.3f} µs")
    print(f"binding overhead per call: {call_us - loop_us:.3f} - {rust_ns / 1e3:.3f} = {over:.3f} µs "
          f"(target <= 2 µs: {'met' if over <= 2.0 else 'NOT met'})")


def main():
    ap = argparse.ArgumentParser(description="the wheel's Nervous.step vs a pure-Python port")
    ap.add_argument("--reps", type=int, default=3, help="runs of the loop per variant")
    ap.add_argument("--calls", type=int, default=100_000, help="calls per overhead round")
    ap.add_argument("--only", choices=["loop", "overhead"], help="run one of the two parts")
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f} (1 min)")
    if args.only != "overhead":
        loop_bench(args.reps)
    if args.only != "loop":
        overhead_bench(args.calls)


if __name__ == "__main__":
    main()
