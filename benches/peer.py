#!/usr/bin/env python3
"""Peer benchmark: the finger-press loop in Python with PyPI `mujoco` + numpy.

Same model (models/scene_touch.xml), same 1 ms step, same duration and the same scripted
finger motion as scenarios/finger-press.json; per step an equivalent impedance + tissue-spike
loop:

  mj_step1 -> deepest fingertip contact (depth, point, normal) -> M (mj_fullM, robot block),
  A = sqrt(M) (numpy eigh), tau_G (mj_rne with qdot = 0 on a second MjData after
  mj_kinematics/mj_comPos/mj_comVel: the MuJoCo calls a Python user would make; the Rust
  harness computes tau_G from step1's kinematics without MuJoCo calls,
  mujoco::Data::gravity_torque_after_step1), J_c (mj_jac) ->
  r(delta) of Eqs. (1)-(2) over the three tissue layers -> tau = K(q0 - q) - D qdot + tau_G
  + J_c^T u_c k r, D = zeta (A K1 + K1 A) -> ctrl -> mj_step2 -> contact normal forces.

It is not the aRNS (no spiking state machine, classes or adaptation): it is the per-step work
a Python user of MuJoCo would do for the same sensing and control, so it is a lower bound on
a Python implementation's cost.

Usage: python3 benches/peer.py [--reps N]   (creates /tmp/arns-peer-venv on first use; needs
Debian's python3-venv)
Prints the wall time, us/step and the real-time factor (simulated s / wall s).
"""
import json
import math
import os
import subprocess
import sys
import time

VENV = "/tmp/arns-peer-venv"
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def ensure_venv():
    py = os.path.join(VENV, "bin", "python")
    if os.path.realpath(sys.prefix) == os.path.realpath(VENV):
        return
    ready = os.path.exists(py) and subprocess.call(
        [py, "-c", "import mujoco, numpy"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    ) == 0
    if not ready:
        # (Re)create: a half-made venv from an interrupted first run is replaced.
        if subprocess.call([sys.executable, "-m", "venv", "--clear", VENV]) != 0:
            sys.exit(
                f"benches/peer.py: cannot create a virtual environment at {VENV} "
                "(on Debian: apt-get install -y python3-venv)"
            )
        if subprocess.call([py, "-m", "pip", "install", "-q", "mujoco", "numpy"]) != 0:
            sys.exit(
                "benches/peer.py: pip could not install mujoco and numpy from PyPI "
                f"into {VENV} (network or index problem; see pip's message above)"
            )
    os.execv(py, [py] + sys.argv)


ensure_venv()

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

FULLM_NEW = False


class Motion:
    def __init__(self, mocap, knots):
        self.mocap, self.knots = mocap, knots

    def at(self, t):
        k = self.knots
        if t <= k[0][0]:
            return k[0][1]
        for (t0, p0), (t1, p1) in zip(k, k[1:]):
            if t <= t1:
                span = t1 - t0
                s = (1.0 - math.cos(math.pi * (t - t0) / span)) / 2.0 if span > 0 else 1.0
                return p0 + (p1 - p0) * s
        return k[-1][1]


def main():
    reps = int(sys.argv[sys.argv.index("--reps") + 1]) if "--reps" in sys.argv else 3
    # The resolved scenario (`arns show`): the committed file extends a base.
    arns = os.environ.get("ARNS_BIN") or os.path.join(ROOT, "target", "release", "arns")
    sc = json.loads(subprocess.run([arns, "show", "finger-press"], check=True,
                                   capture_output=True, text=True).stdout)
    m = mujoco.MjModel.from_xml_path(os.path.join(ROOT, "models", sc["model"]))
    m.opt.timestep = sc["timestep_s"]
    dt = sc["timestep_s"]
    steps = int(round(sc["duration_s"] / dt))
    rb = sc["robot"]
    jid = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in rb["joints"]]
    aid = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in rb["actuators"]]
    qadr = np.array([m.jnt_qposadr[j] for j in jid])
    dadr = np.array([m.jnt_dofadr[j] for j in jid])
    aid = np.array(aid)
    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, rb["keyframe"])
    tissue = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, rb["tissue_geoms"][0])
    tissue_body = m.geom_bodyid[tissue]
    layers = sc["arns"]["tissue"]["layers"]
    thick = [l["thickness_m"] for l in layers]
    dens = [l["density_per_m3"] for l in layers]
    k_ref = sc["arns"]["control"]["k_ref_nm_per_rad"]
    zeta = sc["arns"]["control"]["damping_ratio"]
    r_c = 0.008  # the finger pad sphere
    k_r = 2.0  # N per count: a pain force along u_c, the r-term of Eq. (23)
    events = []
    for ev in sc["events"]:
        (kind, a), = ev["action"].items()
        body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, a["body"])
        events.append((ev["at_s"], kind, m.body_mocapid[body], np.array(a["to_m"]), a))
    nv = m.nv
    global FULLM_NEW
    FULLM_NEW = not hasattr(mujoco.MjData(m), "qM")

    def r_of_delta(delta):  # Eqs. (1)-(2): sum_i V_i(dd_i) rho_i, V = dd pi (2 r_c dd - dd^2)
        start, count = 0.0, 0.0
        for b, rho in zip(thick, dens):
            dd = min(max(delta - start, 0.0), b)
            if dd <= 0.0:
                break
            d2 = r_c * r_c if dd >= r_c else 2 * r_c * dd - dd * dd
            count += dd * math.pi * d2 * rho
            start += b
        return count

    def run_once():
        d = mujoco.MjData(m)
        scratch = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, key)
        q0 = d.qpos[qadr].copy()
        K = np.full(len(jid), k_ref)
        K1 = np.sqrt(K)
        full_m = np.zeros((nv, nv))
        grav = np.zeros(nv)
        jacp = np.zeros((3, nv))
        fc = np.zeros(6)
        motions = {}
        nxt = 0
        peak_f = 0.0
        t0 = time.perf_counter()
        for k in range(steps):
            t = k * dt
            while nxt < len(events) and events[nxt][0] <= t + 0.5 * dt:
                _, kind, mc, to, a = events[nxt]
                frm = d.mocap_pos[mc].copy()
                if kind == "move_mocap":
                    knots = [(t, frm), (t + a["duration_s"], to)]
                else:
                    t1 = t + a["approach_s"]
                    t2 = t1 + a["hold_s"]
                    knots = [(t, frm), (t1, to), (t2, to), (t2 + a["release_s"], frm)]
                motions[mc] = Motion(mc, knots)
                nxt += 1
            for mc, mo in list(motions.items()):
                d.mocap_pos[mc] = mo.at(t)
                if mo.knots[-1][0] <= t:
                    del motions[mc]
            mujoco.mj_step1(m, d)
            # deepest tissue contact
            best, bd = -1, 0.0
            for i in range(d.ncon):
                c = d.contact[i]
                if c.geom1 == tissue or c.geom2 == tissue:
                    if -c.dist > bd:
                        best, bd = i, -c.dist
            if FULLM_NEW:  # mujoco >= 3.4: mj_fullM(m, d, dst)
                mujoco.mj_fullM(m, d, full_m)
            else:
                mujoco.mj_fullM(m, full_m, d.qM)
            M = full_m[np.ix_(dadr, dadr)]
            w, V = np.linalg.eigh(M)
            A = (V * np.sqrt(w)) @ V.T
            scratch.qpos[:] = d.qpos
            scratch.mocap_pos[:] = d.mocap_pos
            scratch.mocap_quat[:] = d.mocap_quat
            scratch.qvel[:] = 0.0
            mujoco.mj_kinematics(m, scratch)
            mujoco.mj_comPos(m, scratch)
            mujoco.mj_comVel(m, scratch)
            mujoco.mj_rne(m, scratch, 0, grav)
            q = d.qpos[qadr]
            qd = d.qvel[dadr]
            D = zeta * (A * K1[None, :] + K1[:, None] * A)
            tau = K * (q0 - q) - D @ qd + grav[dadr]
            if best >= 0:
                c = d.contact[best]
                n = c.frame[:3]
                u = n if c.geom2 == tissue else -n
                mujoco.mj_jac(m, d, jacp, None, c.pos, tissue_body)
                r = r_of_delta(bd)
                tau = tau + (jacp[:, dadr].T @ u) * (k_r * r)
            d.ctrl[aid] = tau
            mujoco.mj_step2(m, d)
            if best >= 0:
                total = 0.0
                for i in range(d.ncon):
                    c = d.contact[i]
                    if (c.geom1 == tissue or c.geom2 == tissue) and c.dist < 0:
                        mujoco.mj_contactForce(m, d, i, fc)
                        total += max(fc[0], 0.0)
                peak_f = max(peak_f, total)
        return time.perf_counter() - t0, peak_f

    print(f"mujoco {mujoco.__version__}, numpy {np.__version__}, python {sys.version.split()[0]}")
    print(f"finger-press: {steps} steps of {dt} s, nv = {nv}, {reps} runs")
    times = []
    for i in range(reps):
        s, pf = run_once()
        times.append(s)
        print(f"run {i}: {s:.3f} s, {s / steps * 1e6:.2f} us/step, RTF {sc['duration_s'] / s:.2f}, peak F {pf:.2f} N")
    times.sort()
    med = times[len(times) // 2]
    print(f"median: {med:.3f} s = {med / steps * 1e6:.2f} us/step, real-time factor {sc['duration_s'] / med:.2f}")


if __name__ == "__main__":
    main()
