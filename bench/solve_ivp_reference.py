"""A plain scipy.integrate.solve_ivp implementation of the same TSLIP + VP equations.

Written independently of the kernel, from the paper's eqs. (1)-(2) and
tslip_vp/core/CONVENTIONS.md: the benchmark's speed baseline and the test
suite's accuracy cross-check (open-loop commands). The hip law is continuous, or
sampled (`rate`): the VP torque computed from the state at each tick t = k / rate,
held until the next tick, zero from a touch-down until the next tick; a torque
above `tau_max` is refused (TorqueRefused). The ground of each step can differ.
"""
import math

import numpy as np
from scipy.integrate import solve_ivp


class TorqueRefused(Exception):
    """Sampled mode: the torque of tick `tick` (state `state` at `time`) exceeds tau_max."""

    def __init__(self, tick, time, state, tau):
        super().__init__(f"tick {tick}: |{tau}| > tau_max")
        self.tick, self.time, self.state, self.tau = tick, time, state, tau


class ReferenceTSLIP:
    def __init__(self, m=80.0, J=4.58, l0=1.0, k=20000.0, d_hip=0.1, g=9.81, c=0.0,
                 theta_td=1.17, r_vp=-0.3, theta_vp=0.0, body_frame=False, rtol=1e-12, atol=1e-12,
                 rate=None, tau_max=math.inf):
        self.m, self.J, self.l0, self.k, self.dh, self.g, self.c = m, J, l0, k, d_hip, g, c
        self.theta_td, self.r_vp, self.theta_vp, self.body = theta_td, r_vp, theta_vp, body_frame
        self.rtol, self.atol = rtol, atol
        self.period = None if rate is None else 1.0 / rate
        self.tau_max = tau_max
        self.torques = []          # sampled: (tick, tau) of every stance tick

    # --- equations ------------------------------------------------------
    def hip(self, s):
        x, y, th = s[0], s[1], s[2]
        return x - self.dh * math.cos(th), y - self.dh * math.sin(th)

    def stance_forces(self, s, foot, tau=None):
        """GRF and leg length; tau None: the VP law (continuous), else the held torque."""
        x, y, th, xd, yd, thd = s
        hx, hy = self.hip(s)
        hxd = xd + self.dh * math.sin(th) * thd
        hyd = yd - self.dh * math.cos(th) * thd
        d = np.array([hx - foot[0], hy - foot[1]])
        l = math.hypot(*d)
        u = d / l
        n = np.array([-u[1], u[0]])
        ld = u @ np.array([hxd, hyd])
        fa = (self.l0 - l) * (self.k - self.c * ld)
        if tau is None:
            ang = th + self.theta_vp if self.body else math.pi / 2 + self.theta_vp
            vp = np.array([x, y]) + self.r_vp * np.array([math.cos(ang), math.sin(ang)])
            w = vp - np.asarray(foot)
            ft = fa * (w @ n) / (w @ u)          # GRF parallel to foot -> VP
        else:
            ft = tau / l                          # massless leg: tau = l F_t
        F = fa * u + ft * n
        return F, l

    def vp_torque(self, s, foot):
        """The torque the VP law asks for at state s: l F_t."""
        F, l = self.stance_forces(s, foot)
        hx, hy = self.hip(s)
        u = np.array([hx - foot[0], hy - foot[1]]) / l
        return l * (F @ np.array([-u[1], u[0]]))

    def stance_rhs(self, t, s, foot, tau=None):
        F, _ = self.stance_forces(s, foot, tau)
        x, y = s[0], s[1]
        rcf = np.array([foot[0] - x, foot[1] - y])
        thdd = (rcf[0] * F[1] - rcf[1] * F[0]) / self.J
        return [s[3], s[4], s[5], F[0] / self.m, F[1] / self.m - self.g, thdd]

    def flight_rhs(self, t, s):
        return [s[3], s[4], s[5], 0.0, -self.g, 0.0]

    # --- one apex-to-apex step -----------------------------------------
    def step(self, apex, ground=0.0, t0=0.0):
        """apex = (x, y, theta, x_dot, theta_dot) at time t0 -> next apex (same layout) and
        the step's duration; `ground` is the ground height of this step."""
        x, y, th, xd, thd = apex
        s = np.array([x, y, th, xd, 0.0, thd])
        o = dict(rtol=self.rtol, atol=self.atol, method="DOP853")

        def touchdown(t, s):
            return s[1] - self.dh * math.sin(s[2]) - self.l0 * math.sin(self.theta_td) - ground
        touchdown.terminal, touchdown.direction = True, -1
        r = solve_ivp(self.flight_rhs, (t0, t0 + 5), s, events=touchdown, **o)
        s = r.y_events[0][0]
        t = r.t_events[0][0]
        hx, hy = self.hip(s)
        foot = (hx + self.l0 * math.cos(self.theta_td), ground)
        t, s = (self._stance_continuous if self.period is None else self._stance_sampled)(
            t, s, foot, o)

        def apex_ev(t, s):
            return s[4]
        apex_ev.terminal, apex_ev.direction = True, -1
        r = solve_ivp(self.flight_rhs, (t, t + 5), s, events=apex_ev, **o)
        s = r.y_events[0][0]
        return (s[0], s[1], s[2], s[3], s[5]), r.t_events[0][0] - t0

    def _stance_events(self, foot, tau):
        def leg_length(t, s, *args):
            return self.stance_forces(s, foot, tau)[1] - self.l0
        leg_length.terminal, leg_length.direction = True, 1

        def grf_zero(t, s, *args):
            return self.stance_forces(s, foot, tau)[0][1]
        grf_zero.terminal, grf_zero.direction = True, -1
        return [leg_length, grf_zero]

    def _stance_continuous(self, t, s, foot, o):
        # start just inside stance: both event functions are 0 at touch-down
        r = solve_ivp(self.stance_rhs, (t, t + 5), s, args=(foot,),
                      events=self._stance_events(foot, None), first_step=1e-6, **o)
        hits = [(te[0], ye[0]) for te, ye in zip(r.t_events, r.y_events) if len(te)]
        return min(hits, key=lambda h: h[0])

    def _stance_sampled(self, t, s, foot, o):
        T = self.period
        tick = math.floor(t / T)
        tau = 0.0                      # from the touch-down to the next tick
        while True:
            t_next = (tick + 1) * T
            r = solve_ivp(self.stance_rhs, (t, t_next), s, args=(foot, tau),
                          events=self._stance_events(foot, tau),
                          first_step=min(1e-6, (t_next - t) / 2), **o)
            hits = [(te[0], ye[0]) for te, ye in zip(r.t_events, r.y_events) if len(te)]
            if hits:
                return min(hits, key=lambda h: h[0])
            t, s, tick = t_next, r.y[:, -1], tick + 1
            tau = self.vp_torque(s, foot)
            self.torques.append((tick, tau))
            if abs(tau) > self.tau_max:
                raise TorqueRefused(tick, t, s, tau)

    def run(self, apex, n_steps, grounds=None):
        """n_steps apex-to-apex steps (commands held) from apex 0 at t = 0; returns the
        apexes and the total time. grounds[i]: the ground of step i (default level)."""
        out, t = [], 0.0
        for i in range(n_steps):
            apex, dt = self.step(tuple(apex), 0.0 if grounds is None else grounds[i], t)
            t += dt
            out.append(apex)
        return out, t
