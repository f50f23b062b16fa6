"""arns.Nervous: faults as in arns-core (finite passive torques, a fault message, class IV),
memory order of J_c and M, shapes, reset."""

import math

import numpy as np
import pytest

import arns
from conftest import resolved_scenario

N = 7
Q_TASK = np.array([0.0, 0.52, 0.0, -0.87, 0.0, 0.17, 0.0])


def bench_inputs():
    """The inputs of crates/arns-core/benches/step.rs: an SPD M, a 3x7 J_c, q, qd, tau_G."""
    b = np.array([[((i * 7 + j * 3) % 11) * 0.05 - 0.2 for j in range(N)] for i in range(N)])
    m = b.T @ b + np.eye(N) * 0.3
    jc = np.array([[((i + 2 * j) % 5) * 0.1 - 0.2 for j in range(N)] for i in range(3)])
    q = np.array([0.01, 0.52, 0.0, -0.87, 0.0, 0.17, 0.0])
    qd = np.full(N, 0.01)
    g = np.array([0.0, 20.0, 0.0, -5.0, 0.0, 0.5, 0.0])
    return m, jc, q, qd, g


def bench_depth(k):
    return 8e-4 + 5e-9 * k + 2e-6 * math.sin(0.3 * k)


@pytest.fixture(scope="module")
def fp_config():
    sc = resolved_scenario("finger-press")
    return arns.Config(sc["arns"]), sc["arns"]


def run(cfg, steps, jc_of=lambda jc: jc, m_of=lambda m: m):
    m, jc, q, qd, g = bench_inputs()
    ns = arns.Nervous(cfg, N, 1e-3, Q_TASK)
    u = np.array([0.0, 0.6, 0.8])
    c = arns.Contact(0.0, 0.008, u, jc_of(jc))
    taus = []
    for k in range(steps):
        c.depth = bench_depth(k)
        taus.append(ns.step([c], q, qd, m_of(m), g))
    return np.array(taus), ns


def test_nan_gives_finite_passive_torques_and_a_fault(fp_config):
    cfg, raw = fp_config
    m, jc, q, qd, g = bench_inputs()
    ns = arns.Nervous(cfg, N, 1e-3, Q_TASK)
    c = arns.Contact(5e-4, 0.008, np.array([0.0, 0.6, 0.8]), jc)
    ns.step([c], q, qd, m, g)
    assert ns.fault is None and ns.pain < 4
    q_nan = q.copy()
    q_nan[2] = np.nan
    tau = ns.step([c], q_nan, qd, m, g)
    assert np.all(np.isfinite(tau))
    assert ns.fault == "robot.q[2] = NaN: expected finite"
    assert ns.pain == 4
    # The passive law of arns-core: tau = tau_G - D_IV qd (D_IV = 10 N m s/rad here), K_d = 0.
    d_iv = raw["control"]["class_iv_damping_nm_s_per_rad"]
    assert np.array_equal(tau, g - d_iv * qd)
    assert np.array_equal(ns.k_d, np.zeros(N))
    # NaN in the stimulus and the robot terms at once: torques are still finite (0 for the
    # joints whose tau_G and qd are both non-finite).
    c.depth = float("nan")
    g_nan = g.copy()
    g_nan[1] = np.nan
    qd_nan = qd.copy()
    qd_nan[1] = np.inf
    tau = ns.step([c], q, qd_nan, m, g_nan)
    assert np.all(np.isfinite(tau)) and tau[1] == 0.0
    assert ns.fault == "stimulus.depth_m = NaN: expected finite and >= 0"
    # Class IV is latched until a human reset; clean input afterwards is fault-free.
    c.depth = 5e-4
    ns.step([c], q, qd, m, g)
    assert ns.fault is None and ns.pain == 4
    ns.reset()
    ns.step([c], q, qd, m, g)
    assert ns.pain < 4


def test_nan_in_jacobian_or_mass_is_a_fault(fp_config):
    cfg, _ = fp_config
    m, jc, q, qd, g = bench_inputs()
    ns = arns.Nervous(cfg, N, 1e-3, Q_TASK)
    jc_nan = jc.copy()
    jc_nan[1, 4] = np.nan
    tau = ns.step([arns.Contact(5e-4, 0.008, np.array([0, 0, 1.0]), jc_nan)], q, qd, m, g)
    assert np.all(np.isfinite(tau)) and ns.fault == "stimulus.contact_jacobian = NaN: expected finite"
    ns.reset()
    m_nan = m.copy()
    m_nan[3, 3] = np.nan
    tau = ns.step([], q, qd, m_nan, g)
    assert np.all(np.isfinite(tau)) and ns.fault.startswith("robot.mass[")


def test_fortran_order_jacobian_and_mass_give_the_same_torques(fp_config):
    cfg, _ = fp_config
    want, ns = run(cfg, 300)
    assert ns.pain >= 2, "the bench depths cause pain with the finger-press thresholds"
    assert np.abs(want).max() > 1.0
    for jc_of, m_of in [
        (np.asfortranarray, lambda m: m),
        (lambda jc: np.ascontiguousarray(jc.T).T, np.asfortranarray),  # a transposed (n,3) buffer
        (lambda jc: np.repeat(jc, 2, axis=1)[:, ::2], lambda m: m),  # strided view
        (lambda jc: jc.tolist(), lambda m: m.tolist()),  # plain lists
    ]:
        got, _ = run(cfg, 300, jc_of, m_of)
        assert np.array_equal(got.view(np.uint64), want.view(np.uint64))


def test_wrong_shapes_raise_with_the_argument_named(fp_config):
    cfg, _ = fp_config
    m, jc, q, qd, g = bench_inputs()
    ns = arns.Nervous(cfg, N, 1e-3, Q_TASK)
    u = np.array([0, 0, 1.0])
    with pytest.raises(ValueError, match=r"contacts\[0\].J_c: shape \(7, 3\), expected \(3, 7\)"):
        ns.step([arns.Contact(1e-4, 0.008, u, jc.T)], q, qd, m, g)
    with pytest.raises(ValueError, match=r"M: shape \(7, 6\), expected \(7, 7\)"):
        ns.step([], q, qd, m[:, :6], g)
    with pytest.raises(ValueError, match=r"qd: shape \(6,\), expected \(7,\)"):
        ns.step([], q, qd[:6], m, g)
    with pytest.raises(ValueError, match="2 stimuli, expected 0 or 1"):
        c = arns.Contact(1e-4, 0.008, u, jc)
        ns.step([c, c], q, qd, m, g)
    with pytest.raises(arns.ConfigError, match="torque_limit_nm"):
        arns.Nervous(cfg, 6, 1e-3, Q_TASK[:6])
    with pytest.raises(arns.ConfigError, match="dt_s"):
        arns.Nervous(cfg, N, 0.0, Q_TASK)


def test_attributes_follow_the_press(fp_config):
    cfg, _ = fp_config
    taus, ns = run(cfg, 50)
    assert ns.spikes.shape == (4,) and ns.r > 0 and ns.p == ns.spikes[0]
    assert ns.q_d.shape == (N,) and ns.k_d.shape == (N,) and ns.tau_ff.shape == (N,)
    assert np.array_equal(ns.tau, taus[-1])
    assert ns.thermal == 1 and ns.fault is None and ns.n_joints == N and ns.dt == 1e-3
