"""The pure-Python port of Nervous::step (benches/nervous_py.py, the speed benchmark's
reference) agrees with the wheel: same classes and spikes, torques to rounding (its √M is
numpy's eigh, arns-core's a warm-started Newton iteration)."""

import sys

import numpy as np

import arns
from conftest import ROOT, resolved_scenario
from test_nervous import N, Q_TASK, bench_inputs

sys.path.insert(0, str(ROOT / "benches"))
import nervous_py  # noqa: E402


def test_port_matches_the_wheel_through_a_press_and_a_fault():
    sc = resolved_scenario("finger-press")
    cfg = arns.Config(sc["arns"])
    m, jc, q, qd, g = bench_inputs()
    wheel = arns.Nervous(cfg, N, 1e-3, Q_TASK)
    port = nervous_py.Nervous(cfg.to_dict(), N, 1e-3, Q_TASK)
    c = arns.Contact(0.0, 0.008, np.array([0.0, 0.6, 0.8]), jc)
    classes = set()
    for k in range(3000):
        # A press to 2 mm and back in 0.6 s (classes I -> II -> III), then no contact.
        c.depth = 2e-3 * np.sin(np.pi * k / 600) + 1e-6 * np.sin(0.3 * k) if 0 < k < 600 else 0.0
        c.in_contact = c.depth > 0
        qk = q + 1e-4 * np.sin(0.01 * k)
        a = wheel.step([c], qk, qd, m, g)
        b = port.step([c], qk, qd, m, g)
        assert wheel.pain == port.pain and wheel.thermal == port.thermal, k
        assert np.array_equal(wheel.spikes, port.s), k
        np.testing.assert_allclose(b, a, rtol=1e-9, atol=1e-9 * np.abs(a).max())
        classes.add(wheel.pain)
    assert classes == {1, 2, 3}
    qn = q.copy()
    qn[0] = np.nan
    a = wheel.step([c], qn, qd, m, g)
    b = port.step([c], qn, qd, m, g)
    assert wheel.fault == port.fault == "robot.q[0] = NaN: expected finite"
    assert np.array_equal(a, b)
