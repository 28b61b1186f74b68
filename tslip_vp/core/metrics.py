"""Per-step results (StepSummary.msg) from the kernel's step snapshot."""
from __future__ import annotations

from dataclasses import dataclass, asdict, fields

import numpy as np

from . import layout as L


@dataclass(frozen=True)
class StepResult:
    step: int
    valid: bool
    takeoff_reason: int
    t_apex: float               # apex i (start of the step) [s]
    step_time: float
    step_length: float
    stance_time: float
    stance_start_pct: float
    stance_end_pct: float
    duty_factor: float          # stance time / (2 * step time): a stride is two steps
    apex_x: float               # apex i state
    apex_y: float
    apex_height: float          # above the ground of step i
    apex_x_dot: float
    apex_theta: float
    apex_theta_dot: float
    theta_td: float
    r_vp: float
    theta_vp: float
    mean_theta_step: float
    mean_theta_stance: float
    peak_grf_y_bw: float
    peak_grf_x_bw: float
    min_grf_x_bw: float
    mean_grf_y_bw: float
    impulse_y: float
    impulse_braking: float
    impulse_propulsive: float
    work_spring_pos: float
    work_spring_neg: float
    work_damper: float
    work_hip_pos: float
    work_hip_neg: float
    energy: float               # at the end of the step [J]
    ground_height: float
    leg_damping: float          # bilinear damping c in force for the stance [N s/m^2]

    def as_dict(self):
        return asdict(self)


FIELDS = [f.name for f in fields(StepResult)]


def mechanical_energy(obs, m, J, g, k, l0):
    """Total energy at an observation: kinetic + gravity + leg spring."""
    e = 0.5 * m * (obs[L.O_XD] ** 2 + obs[L.O_YD] ** 2) + 0.5 * J * obs[L.O_THD] ** 2
    e += m * g * obs[L.O_Y]
    if obs[L.O_PHASE] > 0.5:
        e += 0.5 * k * (l0 - obs[L.O_L]) ** 2
    return float(e)


def step_means(Q, t_end):
    """Mean trunk pitch over the step and over its stance, from the snapshot Q."""
    t_step = t_end - Q[L.T_APEX]
    i_step = Q[L.I_TH_FLIGHT] + Q[L.I_TH_STANCE]
    mean_step = i_step / t_step if t_step > 0 else float(Q[L.TH])
    t_st = _stance_time(Q, t_end)
    mean_stance = Q[L.I_TH_STANCE] / t_st if t_st > 0 else mean_step
    return float(mean_step), float(mean_stance)


def _stance_time(Q, t_end):
    if Q[L.T_TD] < 0:
        return 0.0
    t_to = Q[L.T_TO] if Q[L.T_TO] >= Q[L.T_TD] else t_end
    return float(t_to - Q[L.T_TD])


def step_result(Q, end_obs, start_obs, model, valid: bool, c: float) -> StepResult:
    """Step i from its snapshot Q, the observation where it ended and apex i; c: its damping."""
    t0 = float(Q[L.T_APEX])
    t1 = float(end_obs[L.O_T])
    t_step = t1 - t0
    t_st = _stance_time(Q, t1)
    bw = model.m * model.g
    mean_step, mean_stance = step_means(Q, t1)
    pct = lambda t: 100.0 * (t - t0) / t_step if (t_step > 0 and t >= 0) else float("nan")
    return StepResult(
        step=int(Q[L.STEP]), valid=bool(valid), takeoff_reason=int(Q[L.TO_REASON]),
        t_apex=t0, step_time=t_step,
        step_length=float(end_obs[L.O_X] - start_obs[L.O_X]),
        stance_time=t_st,
        stance_start_pct=pct(Q[L.T_TD]), stance_end_pct=pct(Q[L.T_TO]),
        duty_factor=t_st / (2.0 * t_step) if t_step > 0 else float("nan"),
        apex_x=float(start_obs[L.O_X]), apex_y=float(start_obs[L.O_Y]),
        apex_height=float(start_obs[L.O_Y] - Q[L.GROUND]),
        apex_x_dot=float(start_obs[L.O_XD]), apex_theta=float(start_obs[L.O_TH]),
        apex_theta_dot=float(start_obs[L.O_THD]),
        theta_td=float(Q[L.THTD]), r_vp=float(Q[L.RVP]), theta_vp=float(Q[L.THVP]),
        mean_theta_step=mean_step, mean_theta_stance=mean_stance,
        peak_grf_y_bw=float(Q[L.PEAK_FY] / bw), peak_grf_x_bw=float(Q[L.PEAK_FX] / bw),
        min_grf_x_bw=float(Q[L.MIN_FX] / bw),
        mean_grf_y_bw=float(Q[L.IMP_Y] / t_st / bw) if t_st > 0 else 0.0,
        impulse_y=float(Q[L.IMP_Y]), impulse_braking=float(Q[L.IMP_XNEG]),
        impulse_propulsive=float(Q[L.IMP_XPOS]),
        work_spring_pos=float(Q[L.W_SP_POS]), work_spring_neg=float(Q[L.W_SP_NEG]),
        work_damper=float(Q[L.W_DP]),
        work_hip_pos=float(Q[L.W_HIP_POS]), work_hip_neg=float(Q[L.W_HIP_NEG]),
        energy=mechanical_energy(end_obs, model.m, model.J, model.g, model.k, model.l0),
        ground_height=float(Q[L.GROUND]), leg_damping=float(c),
    )
