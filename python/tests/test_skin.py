"""arns.Skin: one patch of one slot is arns.Nervous bit for bit (closed loop, faults, reset);
several patches at once each get their own class (cross-checked against arns.Perception with
the patch's settings) and the robot the worst; overflow counts; named-patch errors; reset."""

import copy

import numpy as np
import pytest

import arns
from conftest import resolved_scenario

N = 7
Q_TASK = np.array([0.0, 0.52, 0.0, -0.87, 0.0, 0.17, 0.0])
U = np.array([0.0, 0.6, 0.8])


def bench_inputs():
    """The inputs of crates/arns-core/benches/step.rs: an SPD M, a 3x7 J_c, tau_G."""
    b = np.array([[((i * 7 + j * 3) % 11) * 0.05 - 0.2 for j in range(N)] for i in range(N)])
    m = b.T @ b + np.eye(N) * 0.3
    jc = np.array([[((i + 2 * j) % 5) * 0.1 - 0.2 for j in range(N)] for i in range(3)])
    g = np.array([0.0, 20.0, 0.0, -5.0, 0.0, 0.5, 0.0])
    return m, jc, g


@pytest.fixture(scope="module")
def fp():
    """finger-press's `arns` section (the fingertip: depths of ~1 mm hurt)."""
    raw = resolved_scenario("finger-press")["arns"]
    return arns.Config(raw), raw


@pytest.fixture(scope="module")
def two():
    """two-contacts: its `arns` section and its three patches (fingertip, forearm, upperarm),
    each with its own tissue and thresholds, given to Skin as the scenario states them."""
    sc = resolved_scenario("two-contacts")
    return arns.Config(sc["arns"]), sc["arns"], sc["robot"]["patches"]


def same(a, b):
    """Bit-for-bit equality of float arrays (NaN-safe, -0.0 differs from 0.0)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


def assert_same_outputs(skin, ns):
    for name in ("tau", "q_d", "k_d", "tau_ff", "tau_p", "spikes"):
        assert same(getattr(skin, name), getattr(ns, name)), name
    assert skin.r_eff == ns.r_eff and skin.p == ns.p
    assert skin.pain == ns.pain and skin.thermal == ns.thermal
    assert skin.saturated == ns.saturated and skin.fault == ns.fault
    # The patch's own class returns to I with its slot quiet; the robot's waits for the
    # controller's recovery too.
    assert skin.patch_classes["tip"] <= ns.pain


def object_advance(k):
    """The object's scripted advance into the robot along -u_c, m: 3 mm in 40 ms, then held
    (the arm's yield is taken off it: closed loop)."""
    return 3e-3 * min(k * 1e-3 / 0.04, 1.0)


def test_one_patch_of_one_slot_is_nervous_bit_for_bit_in_a_closed_loop(fp):
    """A 7-joint arm (constant M, gravity tau_G) driven by the torques of each: the contact
    depth is the object's advance minus the arm's yield along u_c, the contact force
    k δ^1.5 u_c acts through J_c^T, and T_AC is above the thermal threshold (1920 counts)
    for 40 ms of the press. Skin and Nervous run their own loops; every output agrees bit for bit every step,
    so the two trajectories are the same."""
    cfg, _ = fp
    m, jc, g = bench_inputs()
    m_inv = np.linalg.inv(m)
    ns = arns.Nervous(cfg, N, 1e-3, Q_TASK)
    skin = arns.Skin(cfg, {"tip": {"max_contacts": 1}}, Q_TASK, 1e-3)
    assert skin.max_contacts == {"tip": 1} and skin.patch_names == ["tip"]
    states = {"ns": [Q_TASK.copy(), np.zeros(N)], "skin": [Q_TASK.copy(), np.zeros(N)]}
    x0 = jc @ Q_TASK
    pains, thermals, touched = [], [], []
    for k in range(6000):
        t_ac = 2100.0 if 20 <= k < 60 else 1700.0
        taus = {}
        for who in ("ns", "skin"):
            q, qd = states[who]
            depth = object_advance(k) - float(U @ (jc @ q - x0))
            touching = depth > 0.0
            if who == "ns":
                c = [arns.Contact(depth, 0.008, U, jc, t_ac=t_ac)] if touching else []
                taus[who] = ns.step(c, q, qd, m, g)
            else:
                # Key 7 while touching: one slot, whatever the key.
                c = [arns.SkinContact("tip", 7, depth, 0.008, U, jc)] if touching else []
                taus[who] = skin.step(c, q, qd, m, g, t_ac=t_ac if touching else 1700.0)
            f = 2e4 * max(depth, 0.0) ** 1.5
            qdd = m_inv @ (taus[who] - g + jc.T @ (f * U))
            qd = qd + 1e-3 * qdd
            states[who] = [q + 1e-3 * qd, qd]
        assert same(taus["skin"], taus["ns"]), k
        assert_same_outputs(skin, ns)
        pains.append(skin.pain)
        thermals.append(skin.thermal)
        touched.append(skin.drives)
    assert same(states["skin"][0], states["ns"][0])
    # The loop went through pain and back, and through the thermal reflex.
    # The press went through classes II and III and the thermal reflex; the arm's retraction
    # ended the contact, and its return touched the object again.
    assert sorted(set(pains)) == [1, 2, 3] and sorted(set(thermals)) == [1, 2]
    ends = [k for k in range(1, 6000) if touched[k] != touched[k - 1]]
    assert ends[0] == 1 and touched[1] == 1  # the object meets the arm after one step
    assert len(ends) >= 3 and touched[ends[1]] == 0 and touched[ends[2]] == 1


def test_one_slot_faults_and_reset_are_nervous_bit_for_bit(fp):
    """Scripted: a press to class IV, a NaN depth, NaN robot terms, steps while latched,
    the human reset, a fresh press: the same outputs as Nervous at every step."""
    cfg, raw = fp
    m, jc, g = bench_inputs()
    q, qd = Q_TASK + 0.01, np.full(N, 0.01)
    ns = arns.Nervous(cfg, N, 1e-3, Q_TASK)
    skin = arns.Skin(cfg, {"tip": {"max_contacts": 1}}, Q_TASK, 1e-3)
    script = [2e-4 * k for k in range(40)] + [float("nan"), 5e-4, None, None, "reset", 5e-4]
    for step in script:
        if step == "reset":
            ns.reset()
            skin.reset()
            continue
        if step is None:
            ns.step([], q, qd, m, g)
            skin.step([], q, qd, m, g)
        else:
            ns.step([arns.Contact(step, 0.008, U, jc, in_contact=True)], q, qd, m, g)
            skin.step([arns.SkinContact("tip", 0, step, 0.008, U, jc)], q, qd, m, g)
        assert_same_outputs(skin, ns)
    q_nan = q.copy()
    q_nan[2] = np.nan
    tau = skin.step([], q_nan, qd, m, g)
    assert skin.fault == "robot.q[2] = NaN: expected finite" and skin.pain == 4
    assert same(tau, g - raw["control"]["class_iv_damping_nm_s_per_rad"] * qd)


def test_two_patches_at_once_each_get_their_class_and_the_robot_the_worst(two):
    """The fingertip and the forearm pressed at once by the same ramp: each patch's class is
    what arns.Perception gives with that patch's settings (its tissue and thresholds), the
    robot's is the worst of them while they rise; the untouched upper arm stays at I."""
    cfg, raw, patches = two
    m, jc, g = bench_inputs()
    skin = arns.Skin(cfg, patches, Q_TASK, 1e-3)
    assert skin.patch_names == ["fingertip", "forearm", "upperarm"]
    assert skin.max_contacts == {"fingertip": 2, "forearm": 4, "upperarm": 4}
    alone = {}
    for name in ("fingertip", "forearm"):
        section = dict(raw)
        for k in ("tissue", "spiking", "interpretation"):
            section[k] = patches[name][k]
        alone[name] = arns.Perception(arns.Config(section), 1e-3)
    q, qd = Q_TASK.copy(), np.zeros(N)
    seen = []
    for k in range(800):
        # 2 µm per step on the fingertip, 4 µm on the forearm.
        tip, arm = 2e-6 * (k + 1), 4e-6 * (k + 1)
        contacts = [
            arns.SkinContact("forearm", 3, arm, 0.04, U, jc),
            arns.SkinContact("fingertip", 1, tip, 0.008, -U, jc),
        ]
        skin.step(contacts, q, qd, m, g)
        want = {
            "fingertip": alone["fingertip"].step(tip, 0.008),
            "forearm": alone["forearm"].step(arm, 0.04),
            "upperarm": 1,
        }
        assert skin.patch_classes == want, k
        assert skin.pain == max(want.values()), k
        assert skin.drives == 2
        seen.append((want["fingertip"], want["forearm"]))
    # The fingertip hurts first (its thresholds and its harder, thinner tissue), the forearm
    # overtakes it at twice the depth; the robot follows the worst.
    assert (2, 1) in seen and (2, 2) in seen
    assert skin.patch_classes == {"fingertip": 2, "forearm": 3, "upperarm": 1}
    assert skin.pain == 3
    slots = skin.slots
    assert [s["key"] for s in slots["fingertip"]] == [1, None]
    assert [s["key"] for s in slots["forearm"]] == [3, None, None, None]
    assert slots["forearm"][0]["in_contact"] and slots["forearm"][0]["depth"] == arm
    assert same(slots["forearm"][0]["spikes"], alone["forearm"].spikes)


def test_overflow_is_counted_and_the_deepest_contacts_are_felt(two):
    """The fingertip has 2 slots: 3 contacts at once leave the shallowest unfelt (counted
    once per unbroken run), a held contact keeps its slot, a new one takes a released slot."""
    cfg, _, patches = two
    m, jc, g = bench_inputs()
    skin = arns.Skin(cfg, patches, Q_TASK, 1e-3)

    def step(*touches):
        cs = [arns.SkinContact("fingertip", key, d, 0.008, U, jc) for key, d in touches]
        skin.step(cs, Q_TASK, np.zeros(N), m, g)
        return [s["key"] for s in skin.slots["fingertip"]], skin.overflow["fingertip"]

    zero = {"now": 0, "contacts": 0, "steps": 0}
    for k in range(5):
        keys, of = step((10, 1e-4), (11, 3e-4), (12, 2e-4))
        assert keys == [11, 12] and of == {"now": 1, "contacts": 1, "steps": k + 1}
    # Key 10 away for a step, then back while 11 and 12 still hold the slots: a second run.
    keys, of = step((11, 3e-4), (12, 2e-4))
    assert keys == [11, 12] and of == {"now": 0, "contacts": 1, "steps": 5}
    keys, of = step((10, 5e-4), (11, 3e-4), (12, 2e-4))
    assert keys == [11, 12] and of == {"now": 1, "contacts": 2, "steps": 6}
    # 11 ends: its slot is released (memory fading), and 10, new and without a free slot,
    # takes it over.
    keys, of = step((10, 5e-4), (12, 2e-4))
    assert keys == [10, 12] and of == {"now": 0, "contacts": 2, "steps": 6}
    assert skin.overflow["forearm"] == zero and skin.overflow["upperarm"] == zero


def test_an_unknown_patch_raises_naming_it_and_steps_nothing(two):
    cfg, _, patches = two
    m, jc, g = bench_inputs()
    skin = arns.Skin(cfg, patches, Q_TASK, 1e-3)
    press = [arns.SkinContact("forearm", 3, 1e-3, 0.04, U, jc)]
    for _ in range(20):
        skin.step(press, Q_TASK, np.zeros(N), m, g)
    snapshot = skin.copy()
    bad = press + [arns.SkinContact("elbow", 4, 1e-3, 0.04, U, jc)]
    with pytest.raises(arns.StimulusError) as e:
        skin.step(bad, Q_TASK, np.zeros(N), m, g)
    assert str(e.value) == (
        'contacts[1].patch = "elbow": no such patch; the skin\'s patches are '
        '"fingertip", "forearm", "upperarm"'
    )
    # The failed call stepped nothing: the next step is the snapshot's next step.
    skin.step(press, Q_TASK, np.zeros(N), m, g)
    snapshot.step(press, Q_TASK, np.zeros(N), m, g)
    assert same(skin.tau, snapshot.tau) and same(skin.slots["forearm"][0]["spikes"],
                                                 snapshot.slots["forearm"][0]["spikes"])


def test_reset_leaves_class_iv_for_every_patch(two):
    cfg, raw, patches = two
    m, jc, g = bench_inputs()
    skin = arns.Skin(cfg, patches, Q_TASK, 1e-3)
    qd = np.full(N, 0.01)
    for k in range(60):
        skin.step([arns.SkinContact("fingertip", 1, 1e-4 * k, 0.008, U, jc),
                   arns.SkinContact("forearm", 2, 2e-5 * k, 0.04, U, jc)], Q_TASK, qd, m, g)
    assert skin.pain == 4 and skin.patch_classes["fingertip"] == 4
    forearm_class = skin.patch_classes["forearm"]
    assert forearm_class < 4
    # Latched: no contact, still IV, passive torque, no stiffness.
    tau = skin.step([], Q_TASK, qd, m, g)
    assert skin.pain == 4 and skin.patch_classes["fingertip"] == 4
    assert same(tau, g - raw["control"]["class_iv_damping_nm_s_per_rad"] * qd)
    assert same(skin.k_d, np.zeros(N))
    skin.reset()
    skin.step([], Q_TASK, qd, m, g)
    assert skin.pain == 1
    assert skin.patch_classes == {"fingertip": 1, "forearm": 1, "upperarm": 1}
    assert same(skin.q_d, Q_TASK) and skin.k_d.min() > 0.0
    # The spiking memory is physical and kept: the fingertip's slot still fades (ξ > 0).
    assert skin.slots["fingertip"][0]["spikes"][3] > 0.0


def test_patch_settings_errors_name_the_patch(two):
    cfg, _, patches = two
    with pytest.raises(arns.ConfigError, match=r"^patches\.tip: unknown field `max`, expected one of"):
        arns.Skin(cfg, {"tip": {"max": 2}}, Q_TASK, 1e-3)
    for bad in (0, 65, 2.0, True, "2"):
        with pytest.raises(arns.ConfigError, match=r"^patches\.tip\.max_contacts = .*: expected an int in 1\.\.=64"):
            arns.Skin(cfg, {"tip": {"max_contacts": bad}}, Q_TASK, 1e-3)
    tissue = copy.deepcopy(patches["forearm"]["tissue"])
    tissue["layers"][1]["thickness_m"] = -1.0
    with pytest.raises(arns.ConfigError, match=r"^patches\.arm\.tissue\.layers\[1\]\.thickness_m: got -1"):
        arns.Skin(cfg, {"tip": None, "arm": {"tissue": tissue}}, Q_TASK, 1e-3)
    tissue["layers"][1]["thickness"] = 0.004
    with pytest.raises(arns.ConfigError, match=r"^at `patches\.arm\.tissue\.layers\[1\]\.thickness`: unknown field"):
        arns.Skin(cfg, {"arm": {"tissue": tissue}}, Q_TASK, 1e-3)
    with pytest.raises(arns.ConfigError, match=r"^patches: got 0, expected at least one patch"):
        arns.Skin(cfg, {}, Q_TASK, 1e-3)
    with pytest.raises(arns.ConfigError, match="dt_s"):
        arns.Skin(cfg, {"tip": None}, Q_TASK, 0.0)
    with pytest.raises(arns.ConfigError, match="torque_limit_nm"):
        arns.Skin(cfg, {"tip": None}, Q_TASK[:6], 1e-3)
    with pytest.raises(TypeError, match="expected a mapping"):
        arns.Skin(cfg, ["tip"], Q_TASK, 1e-3)
    # None: the robot's own tissue, spiking and thresholds, 4 slots (a scenario's default).
    skin = arns.Skin(cfg, {"tip": None, "pad": {}}, Q_TASK, 1e-3)
    assert skin.max_contacts == {"tip": 4, "pad": 4}


def test_wrong_shapes_and_types_raise_naming_the_contact(two):
    cfg, _, patches = two
    m, jc, g = bench_inputs()
    skin = arns.Skin(cfg, patches, Q_TASK, 1e-3)
    ok = arns.SkinContact("forearm", 3, 1e-4, 0.04, U, jc)
    with pytest.raises(ValueError, match=r"^contacts\[1\]\.J_c: shape \(7, 3\), expected \(3, 7\)$"):
        skin.step([ok, arns.SkinContact("forearm", 4, 1e-4, 0.04, U, jc.T)], Q_TASK, np.zeros(N), m, g)
    with pytest.raises(ValueError, match=r"^contacts\[0\]\.u_c: shape \(2,\), expected \(3,\)$"):
        skin.step([arns.SkinContact("forearm", 4, 1e-4, 0.04, U[:2], jc)], Q_TASK, np.zeros(N), m, g)
    with pytest.raises(ValueError, match=r"^M: shape \(7, 6\), expected \(7, 7\)$"):
        skin.step([ok], Q_TASK, np.zeros(N), m[:, :6], g)
    with pytest.raises(TypeError, match=r"^contacts\[0\]: got Contact, expected arns.SkinContact$"):
        skin.step([arns.Contact(1e-4, 0.04, U, jc)], Q_TASK, np.zeros(N), m, g)
    with pytest.raises(ValueError, match=r"^SkinContact\.key = -1: expected an int in \[0, 2\*\*64\)$"):
        arns.SkinContact("forearm", -1, 1e-4, 0.04, U, jc)
    with pytest.raises(TypeError, match="SkinContact.key"):
        ok.key = 1.5
    ok.key = 2**64 - 1
    assert ok.key == 2**64 - 1
    # Nothing was stepped by the failed calls.
    assert skin.pain == 1 and same(skin.tau, np.zeros(N))
    # A non-finite value is a fault, not an exception: class IV, passive torque.
    tau = skin.step([arns.SkinContact("upperarm", 0, float("nan"), 0.04, U, jc)],
                    Q_TASK, np.zeros(N), m, g)
    assert skin.fault == "stimulus.depth_m = NaN: expected finite and >= 0"
    assert skin.pain == 4 and same(tau, g)
