"""A pure-Python (numpy) port of arns-core's `Nervous::step`, the reference for the speed
benchmark benches/python_loop.py: what a Python user would write to get the same nervous
system without the wheel.

It follows crates/arns-core/src line by line (tissue/, spiking/, interpretation/, control/,
nervous.rs) with the same API as `arns.Nervous` (`step(contacts, q, qd, M, tau_g)` -> tau,
attributes `pain`, `p`, `xi`, ...). One deliberate difference: √M is numpy's `eigh` every
step (arns-core keeps a warm-started basis and refines by Newton), so torques agree with the
wheel to rounding (python/tests/test_python_port.py checks it), not bit for bit.
"""

import math

import numpy as np

CHANNELS = ("p", "r", "r_v", "xi")


def spikes(d):
    """A SpikeState from its JSON object (missing channels are 0), as [p, r, r_v, xi]."""
    return np.array([float(d.get(c, 0.0)) for c in CHANNELS])


def per_joint(v, n):
    return np.full(n, float(v)) if not isinstance(v, list) else np.array(v, dtype=float)


class Tissue:
    def __init__(self, c):
        layers = c["layers"]
        self.b = [l["thickness_m"] for l in layers]
        self.rho = [l["density_per_m3"] for l in layers]
        self.c_e = c["effective_depth_factor"]
        self.linear = c.get("effective_depth_reading", "per_layer") == "linear_clamped"
        nu, e = layers[0]["poisson_ratio"], layers[0]["youngs_modulus_pa"]
        c_t = (1.0 - nu * nu) / e
        c_o = (1.0 - c["object_poisson_ratio"] ** 2) / c["object_youngs_modulus_pa"]
        self.share = 1.0 if c.get("tissue_depth", "overlap") == "overlap" else c_t / (c_t + c_o)
        self.robot_radius = c.get("robot_radius_m")
        self.e_star = 1.0 / (c_t + c_o)
        self.total = sum(self.b)

    def tissue_depth(self, overlap):
        return overlap if self.share == 1.0 else self.share * overlap

    def count(self, depth, r_c):
        """Eqs. (1)-(2): sum over layers of V_i rho_i."""
        start = count = 0.0
        for b, rho in zip(self.b, self.rho):
            dd = min(max(depth - start, 0.0), b)
            if dd <= 0.0:
                break
            d2 = r_c * r_c if dd >= r_c else 2.0 * r_c * dd - dd * dd
            count += dd * math.pi * d2 * rho
            start += b
        return count

    def effective_depth(self, depth):
        """Eq. (5), delta*."""
        d = max(depth, 0.0)
        if self.linear:
            return min(self.c_e * d, self.total)
        b1, b2, b3 = self.b
        if d <= b1:
            above, b = 0.0, b1
        elif d <= b1 + b2:
            above, b = b1, b2
        else:
            above, b = b1 + b2, b3
        return above + min(self.c_e * (d - above), b)

    def hertz_energy(self, depth, r_c):
        d = min(max(depth, 0.0), self.total)
        rr = self.robot_radius
        r = rr * r_c / (rr + r_c) if rr is not None else r_c
        return 8.0 / 15.0 * self.e_star * math.sqrt(r) * d * d * math.sqrt(d)


class DeltaRStack:
    """Eqs. (9)-(11), Algorithm 1: the stack of increments with their step parities."""

    def __init__(self, capacity):
        self.hi, self.phase, self.sums, self.capacity = [], [], [0.0, 0.0], max(capacity, 1)

    def update(self, r, k):
        parity = k & 1
        r = max(r, 0.0) if math.isfinite(r) else 0.0
        hi, ph, sums = self.hi, self.phase, self.sums
        top = hi[-1] if hi else 0.0
        if r > top:
            inc = r - top
            if len(hi) < self.capacity:
                hi.append(r)
                ph.append(parity)
                sums[parity] += inc
            else:
                hi[-1] = r
                sums[ph[-1]] += inc
        elif r < top:
            while hi and r - (hi[-2] if len(hi) >= 2 else 0.0) <= 0.0:
                lo = hi[-2] if len(hi) >= 2 else 0.0
                sums[ph[-1]] -= hi[-1] - lo
                hi.pop()
                ph.pop()
            if hi:
                sums[ph[-1]] -= hi[-1] - r
                hi[-1] = r
            else:
                sums[0] = sums[1] = 0.0
        return min(max(sums[parity], 0.0), r)


class SpikeEncoder:
    def __init__(self, c, dt):
        self.stack = DeltaRStack(c["stack_capacity"])
        self.growth, self.decay, self.dt = c["xi_growth_per_j"], c["xi_decay_per_s2"], dt
        self.xi = self.xi_tv = 0.0
        self.since_tv = 0
        self.prev_depth = self.prev_r = self.prev_energy = 0.0
        self.k = 0
        self.s = np.zeros(4)
        self.r_eff = 0.0

    def step(self, tissue, depth, r_c):
        td = tissue.tissue_depth(depth)
        r = tissue.count(td, r_c)
        p = tissue.count(tissue.effective_depth(td), r_c)
        r_v = abs(r - self.prev_r) / self.dt
        energy = tissue.hertz_energy(depth, r_c)
        if depth > self.prev_depth:  # Eqs. (7)-(8)
            self.xi += self.growth * max(energy - self.prev_energy, 0.0)
            self.xi_tv, self.since_tv = self.xi, 0
        elif self.xi > 0.0:
            self.since_tv += 1
            t = self.since_tv * self.dt
            self.xi = max(self.xi_tv - 0.5 * self.decay * t * t, 0.0)
        self.r_eff = self.stack.update(r, self.k)
        self.prev_depth, self.prev_r, self.prev_energy = depth, r, energy
        self.k += 1
        self.s = np.array([p, r, r_v, self.xi])
        return self.s


class PainInterpreter:
    def __init__(self, c):
        self.th = [spikes(t) for t in c["thresholds"]]
        self.sel = [CHANNELS.index(ch) for ch in c["switch_channels"]]
        self.all = c.get("switch_rule", "any") == "all"
        self.cls = 1

    def reaches(self, s, th):
        hits = [s[i] >= th[i] for i in self.sel]
        return all(hits) if self.all else any(hits)

    def update(self, s, recovered):
        if self.cls == 4:
            return 4
        level = 4 if self.reaches(s, self.th[2]) else 3 if self.reaches(s, self.th[1]) else (
            2 if self.reaches(s, self.th[0]) else 1)
        if level > self.cls:
            self.cls = level
        elif level == 1 and self.cls > 1 and recovered:
            self.cls = 1
        return self.cls


class ThermalMonitor:
    def __init__(self, c, dt):
        self.h, self.hold, self.dt = c["threshold_counts"], c["hold_s"], dt
        self.cls, self.timer, self.entered = 1, 0.0, False

    def update(self, t_ac):
        above = t_ac > self.h
        self.entered = False
        if self.cls == 1:
            if above:
                self.cls, self.entered, self.timer = 2, True, 0.0
        elif above:
            self.timer = 0.0
        else:
            self.timer += self.dt
            if self.timer >= self.hold - 1e-9 * self.dt:
                self.cls, self.timer = 1, 0.0
        return self.cls


class NotSpd(Exception):
    pass


def mass_sqrt(m):
    """√M by eigh, rejecting M as arns-core's validate() and refresh checks do."""
    if not np.all(np.isfinite(m)):
        raise NotSpd
    max_abs = np.abs(m).max()
    if max_abs == 0.0 or np.abs(m - m.T).max() > 1e-9 * max_abs:
        raise NotSpd
    w, v = np.linalg.eigh(m)
    if w[0] <= 1e-14 * w[-1]:
        raise NotSpd
    return (v * np.sqrt(w)) @ v.T


class PainController:
    """Eq. (15) with the adaptations of Eqs. (16)-(25) and the thermal retraction."""

    def __init__(self, cfg, q_task, dt):
        n = len(q_task)
        c, th = cfg["control"], cfg["thermal"]
        self.n, self.dt, self.zeta = n, dt, c["damping_ratio"]
        self.q_task = np.array(q_task, dtype=float)
        self.k_ref = per_joint(c["k_ref_nm_per_rad"], n)
        self.k_max = per_joint(c["k_max_nm_per_rad"], n)
        self.d_iv = per_joint(c["class_iv_damping_nm_s_per_rad"], n)
        self.lim = per_joint(c["torque_limit_nm"], n)
        self.cls = [{
            "k_q": spikes(g["k_q"]), "k_k": spikes(g["k_k"]), "k_tau": spikes(g["k_tau"]),
            "q_acc": per_joint(g["q_recovery_accel_rad_per_s2"], n),
            "k_acc": per_joint(g["k_relax_accel_nm_per_rad_s2"], n),
            "tau_acc": per_joint(g["tau_recovery_accel_nm_per_s2"], n),
            "w": per_joint(g["w_comp_nm_per_rad_s"], n),
        } for g in c["classes"]]
        self.th = th
        self.default_sign = per_joint(th["default_sign"], n)
        z = lambda: np.zeros(n)  # noqa: E731
        self.q_d_pain = self.q_task.copy()
        self.q_rec_speed, self.dk, self.dk_speed = z(), z(), z()
        self.tau_p, self.tau_p_speed, self.prev_s = z(), z(), np.zeros(4)
        self.comp_int, self.q_tc, self.comp_active = z(), z(), False
        self.th_offset, self.th_target, self.th_speed = z(), z(), z()
        self.prev_engaged = False
        self.q_d, self.k_d, self.tau_ff, self.tau = self.q_task.copy(), self.k_ref.copy(), z(), z()

    def fully_recovered(self):
        return (np.array_equal(self.q_d_pain, self.q_task) and not self.dk.any()
                and not self.tau_p.any())

    def passive(self, qd, g):
        g = np.where(np.isfinite(g), g, 0.0) if len(g) == self.n else np.zeros(self.n)
        qd = np.where(np.isfinite(qd), qd, 0.0) if len(qd) == self.n else np.zeros(self.n)
        self.tau = g - self.d_iv * qd
        self.k_d = np.zeros(self.n)
        self.tau_ff = np.zeros(self.n)
        return self.saturate()

    def saturate(self):
        t = np.where(np.isfinite(self.tau), self.tau, 0.0)
        over = np.abs(t) > self.lim
        self.tau = np.clip(t, -self.lim, self.lim)
        return int(over.sum())

    def update_tau_p(self, g, engaged, s):
        dt = self.dt
        if engaged:
            paired = 0.5 * (s + self.prev_s)
            paired[2] = s[2]
            kt = float(g["k_tau"] @ paired)
        else:
            kt = 0.0
        self.prev_s = s
        for j in range(self.n):
            drive = kt * self.dir[j] if engaged else 0.0
            t = self.tau_p[j]
            same = drive * t >= 0.0
            if same and abs(drive) >= abs(t):
                self.tau_p[j], self.tau_p_speed[j] = drive, 0.0
            else:
                self.tau_p_speed[j] += g["tau_acc"][j] * dt
                mag = abs(t) - self.tau_p_speed[j] * dt
                floor = abs(drive) if same else 0.0
                if mag > floor:
                    self.tau_p[j] = math.copysign(mag, t)
                elif floor > 0.0:
                    self.tau_p[j] = drive
                else:
                    self.tau_p[j] = self.tau_p_speed[j] = 0.0

    def adapt(self, g, engaged, s):
        dt = self.dt
        if engaged:
            self.q_d_pain += float(g["k_q"] @ s) * self.dir * dt
            self.dk = np.clip(self.dk + float(g["k_k"] @ s) * dt, 0.0, self.k_max - self.k_ref)
        else:
            for j in range(self.n):
                e = self.q_d_pain[j] - self.q_task[j]
                if e != 0.0:
                    self.q_rec_speed[j] += g["q_acc"][j] * dt
                    step = self.q_rec_speed[j] * dt
                    if step >= abs(e):
                        self.q_d_pain[j], self.q_rec_speed[j] = self.q_task[j], 0.0
                    else:
                        self.q_d_pain[j] -= math.copysign(step, e)
                if self.dk[j] > 0.0:
                    self.dk_speed[j] += g["k_acc"][j] * dt
                    self.dk[j] -= self.dk_speed[j] * dt
                    if self.dk[j] <= 0.0:
                        self.dk[j] = self.dk_speed[j] = 0.0
        self.k_d = np.minimum(self.k_ref + self.dk, self.k_max)

    def thermal_step(self, thermal, entered, in_contact):
        th, dt = self.th, self.dt
        if entered:
            vmax = np.abs(self.dir).max() if in_contact else 0.0
            for j in range(self.n):
                v = self.dir[j]
                sign = math.copysign(1.0, v) if (in_contact and vmax > 0.0 and abs(v) > 1e-9 * vmax) \
                    else self.default_sign[j]
                self.th_target[j] = sign * th["retract_rad"]
        if thermal == 2:
            step = th["retract_speed_rad_per_s"] * dt
            e = self.th_target - self.th_offset
            self.th_offset = np.where(np.abs(e) <= step, self.th_target,
                                      self.th_offset + np.sign(e) * step)
            self.th_speed[:] = 0.0
        else:
            for j in range(self.n):
                e = self.th_offset[j]
                if e != 0.0:
                    self.th_speed[j] += th["recovery_accel_rad_per_s2"] * dt
                    step = self.th_speed[j] * dt
                    if step >= abs(e):
                        self.th_offset[j] = self.th_speed[j] = 0.0
                    else:
                        self.th_offset[j] -= math.copysign(step, e)

    def step(self, s, cls, thermal, entered, in_contact, u_c, j_c, q, qd, m, g_tau):
        g = self.cls[min(cls - 1, 2)]
        engaged = in_contact and s.any()
        if engaged and not self.prev_engaged:
            self.q_rec_speed[:] = 0.0
            self.dk_speed[:] = 0.0
        self.dir = j_c.T @ u_c if in_contact else np.zeros(self.n)
        self.adapt(g, engaged, s)
        self.update_tau_p(g, engaged, s)
        comp_on = cls == 1 and in_contact
        if comp_on and not self.comp_active:
            self.q_tc = np.array(q, dtype=float)
            self.comp_int[:] = 0.0
        if not comp_on:
            self.comp_int[:] = 0.0
        self.comp_active = comp_on
        if comp_on:
            self.comp_int += (self.q_tc - q) * self.dt
        self.tau_ff = self.tau_p + self.cls[0]["w"] * self.comp_int
        self.thermal_step(thermal, entered, in_contact)
        self.q_d = self.q_d_pain + self.th_offset
        a = mass_sqrt(m)  # raises NotSpd
        k = self.k_d
        if np.all(k == k[0]):
            tau_d = (a @ qd) * (self.zeta * (math.sqrt(k[0]) + math.sqrt(k[0])))
        else:
            k1 = np.sqrt(k)
            d = self.zeta * a * (k1[:, None] + k1[None, :])
            try:
                np.linalg.cholesky(d)
            except np.linalg.LinAlgError:
                d = 2.0 * self.zeta * math.sqrt(k.max()) * a
            tau_d = d @ qd
        self.tau = k * (self.q_d - q) - tau_d + self.tau_ff + g_tau
        self.prev_engaged = engaged
        return self.saturate()


def rs(v):
    """A float as Rust's Display writes it (NaN, inf, 1 for 1.0), for identical fault texts."""
    v = float(v)
    if math.isnan(v):
        return "NaN"
    if math.isfinite(v) and v == int(v) and abs(v) < 1e16:
        return str(int(v))
    return repr(v)


def check_stimulus(depth, radius, t_ac):
    if not (math.isfinite(depth) and depth >= 0.0):
        return f"stimulus.depth_m = {rs(depth)}: expected finite and >= 0"
    if not (math.isfinite(radius) and radius > 0.0):
        return f"stimulus.object_radius_m = {rs(radius)}: expected finite and > 0"
    if not math.isfinite(t_ac):
        return f"stimulus.t_ac_counts = {rs(t_ac)}: expected finite"
    return None


class Nervous:
    """arns-core's Nervous in Python: `Nervous(config_dict, n_joints, dt, q_task)` where the
    configuration dict is complete (`arns.Config(...).to_dict()`)."""

    def __init__(self, cfg, n_joints, dt, q_task):
        self.n, self.dt = n_joints, dt
        self.tissue = Tissue(cfg["tissue"])
        self.encoder = SpikeEncoder(cfg["spiking"], dt)
        self.interp = PainInterpreter(cfg["interpretation"])
        self.thermal_mon = ThermalMonitor(cfg["thermal"], dt)
        self.ctrl = PainController(cfg, q_task, dt)
        self.s = np.zeros(4)
        self.pain, self.thermal, self.fault, self.r_eff = 1, 1, None, 0.0

    @property
    def p(self):
        return self.s[0]

    @property
    def xi(self):
        return self.s[3]

    def check_robot(self, in_contact, u_c, j_c, q, qd, m, g):
        n = self.n
        for name, x in (("q", q), ("qdot", qd), ("gravity_torque", g), ("mass", m.ravel(order="F"))):
            bad = np.flatnonzero(~np.isfinite(x))
            if bad.size:
                return f"robot.{name}[{bad[0]}] = {rs(x[bad[0]])}: expected finite"
        if in_contact:
            norm = float(np.linalg.norm(u_c))
            if not (math.isfinite(norm) and 0.9 <= norm <= 1.1):
                return f"stimulus.u_c = {rs(norm)}: expected unit vector (norm in [0.9, 1.1]) while in contact"
            bad = np.flatnonzero(~np.isfinite(j_c.ravel(order="F")))
            if bad.size:
                return f"stimulus.contact_jacobian = {rs(j_c.ravel(order='F')[bad[0]])}: expected finite"
        assert m.shape == (n, n) and j_c.shape == (3, n)
        return None

    def safe(self, qd, g, fault):
        self.interp.cls = 4
        self.ctrl.passive(qd, g)
        self.pain, self.fault = 4, fault
        return self.ctrl.tau

    def step(self, contacts, q, qd, m, g):
        if contacts:
            c = contacts[0]
            depth, r_c, t_ac, in_contact = c.depth, c.radius, c.t_ac, c.in_contact
            u_c = np.asarray(c.u_c, dtype=float) if in_contact else np.zeros(3)
            j_c = np.asarray(c.J_c, dtype=float) if in_contact else np.zeros((3, self.n))
        else:
            depth, r_c, t_ac, in_contact = 0.0, 0.1, 1700.0, False
            u_c, j_c = np.zeros(3), np.zeros((3, self.n))
        q, qd, m, g = (np.asarray(x, dtype=float) for x in (q, qd, m, g))
        fault = check_stimulus(depth, r_c, t_ac) or self.check_robot(in_contact, u_c, j_c, q, qd, m, g)
        if fault:
            return self.safe(qd, g, fault)
        recovered = self.ctrl.fully_recovered()
        s = self.encoder.step(self.tissue, depth, r_c)
        self.s, self.r_eff = s, self.encoder.r_eff
        self.pain = self.interp.update(s, recovered and not s.any())
        self.thermal = self.thermal_mon.update(t_ac)
        self.fault = None
        if self.pain == 4:
            try:
                mass_sqrt(m)
            except NotSpd:
                return self.safe(qd, g, "robot.mass is not symmetric positive definite")
            self.ctrl.passive(qd, g)
            return self.ctrl.tau
        u = u_c / np.linalg.norm(u_c) if in_contact else np.zeros(3)
        try:
            self.ctrl.step(s, self.pain, self.thermal, self.thermal_mon.entered, in_contact,
                           u, j_c, q, qd, m, g)
        except NotSpd:
            return self.safe(qd, g, "robot.mass is not symmetric positive definite")
        return self.ctrl.tau

    def reset(self):
        self.interp.cls = 1
        self.thermal_mon.cls, self.thermal_mon.timer, self.thermal_mon.entered = 1, 0.0, False
        c = self.ctrl
        c.q_d_pain = c.q_task.copy()
        for a in (c.q_rec_speed, c.dk, c.dk_speed, c.tau_p, c.tau_p_speed, c.comp_int,
                  c.th_offset, c.th_target, c.th_speed, c.tau_ff):
            a[:] = 0.0
        c.comp_active = c.prev_engaged = False
        c.q_d, c.k_d = c.q_task.copy(), c.k_ref.copy()
