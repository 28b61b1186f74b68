"""Per-step results (StepSummary.msg) from the kernel's step snapshot.

`step_row` (compiled; the kernel calls it at every apex and terminal event, the
plant node through `Plant`) writes one step's results into a float64 row whose
columns are the fields of `StepResult`, in order (`FIELDS`, `COL`). Batches keep
rows; `StepResult.from_row` makes the object when one is wanted.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np
from numba import njit

from . import layout as L
from .layout import (T_APEX, T_TD, T_TO, I_TH_FLIGHT, I_TH_STANCE, TH, STEP, TO_REASON,
                     GROUND, THTD, RVP, THVP, PEAK_FY, PEAK_FX, MIN_FX, IMP_Y, IMP_XNEG,
                     IMP_XPOS, W_SP_POS, W_SP_NEG, W_DP, W_HIP_POS, W_HIP_NEG,
                     O_T, O_X, O_Y, O_XD, O_YD, O_TH, O_THD, O_PHASE, O_L,
                     P_M, P_J, P_G, P_K, P_L0, P_C)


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
        return {name: getattr(self, name) for name in FIELDS}     # = asdict: every field is flat

    @classmethod
    def from_row(cls, row) -> "StepResult":
        """The result a `step_row` row holds."""
        return cls(*_typed(row.tolist()))

    @staticmethod
    def dict_from_row(row) -> dict:
        """from_row(row).as_dict(), without the object."""
        return dict(zip(FIELDS, _typed(row.tolist())))


def _typed(v: list) -> list:
    """A result row's values with step, valid and takeoff_reason as their types."""
    v[0], v[1], v[2] = int(v[0]), bool(v[1]), int(v[2])
    return v


class StepResults(Sequence):
    """StepResult.as_dict() dicts (what sweeps pass between processes) read as StepResult
    objects, each made when it is read: a reader of a few steps of a long run makes a few."""

    def __init__(self, dicts: Sequence[dict]):
        self._dicts = dicts

    def __len__(self) -> int:
        return len(self._dicts)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [StepResult(**d) for d in self._dicts[i]]
        return StepResult(**self._dicts[i])


FIELDS = [f.name for f in fields(StepResult)]
COL = {name: j for j, name in enumerate(FIELDS)}     # column of each field in a row
N_R = len(FIELDS)
# the columns step_row writes (checked against FIELDS below)
(R_STEP, R_VALID, R_TAKEOFF_REASON, R_T_APEX, R_STEP_TIME, R_STEP_LENGTH, R_STANCE_TIME,
 R_STANCE_START_PCT, R_STANCE_END_PCT, R_DUTY_FACTOR, R_APEX_X, R_APEX_Y, R_APEX_HEIGHT,
 R_APEX_X_DOT, R_APEX_THETA, R_APEX_THETA_DOT, R_THETA_TD, R_R_VP, R_THETA_VP,
 R_MEAN_THETA_STEP, R_MEAN_THETA_STANCE, R_PEAK_GRF_Y_BW, R_PEAK_GRF_X_BW, R_MIN_GRF_X_BW,
 R_MEAN_GRF_Y_BW, R_IMPULSE_Y, R_IMPULSE_BRAKING, R_IMPULSE_PROPULSIVE, R_WORK_SPRING_POS,
 R_WORK_SPRING_NEG, R_WORK_DAMPER, R_WORK_HIP_POS, R_WORK_HIP_NEG, R_ENERGY,
 R_GROUND_HEIGHT, R_LEG_DAMPING) = range(36)
assert N_R == 36 and all(COL[n] == globals()["R_" + n.upper()] for n in FIELDS)


@njit(cache=True, error_model="numpy", _nrt=False)
def mechanical_energy(obs, m, J, g, k, l0):
    """Total energy at an observation: kinetic + gravity + leg spring."""
    e = 0.5 * m * (obs[O_XD] * obs[O_XD] + obs[O_YD] * obs[O_YD]) + 0.5 * J * (obs[O_THD] * obs[O_THD])
    e += m * g * obs[O_Y]
    if obs[O_PHASE] > 0.5:
        c = l0 - obs[O_L]
        e += 0.5 * k * (c * c)
    return e


@njit(cache=True, error_model="numpy", _nrt=False)
def _stance_time(Q, t_end):
    if Q[T_TD] < 0:
        return 0.0
    t_to = Q[T_TO] if Q[T_TO] >= Q[T_TD] else t_end
    return t_to - Q[T_TD]


@njit(cache=True, error_model="numpy", _nrt=False)
def step_means(Q, t_end):
    """Mean trunk pitch over the step and over its stance, from the snapshot Q."""
    t_step = t_end - Q[T_APEX]
    i_step = Q[I_TH_FLIGHT] + Q[I_TH_STANCE]
    mean_step = i_step / t_step if t_step > 0 else Q[TH]
    t_st = _stance_time(Q, t_end)
    mean_stance = Q[I_TH_STANCE] / t_st if t_st > 0 else mean_step
    return mean_step, mean_stance


@njit(cache=True, error_model="numpy", _nrt=False)
def _pct(t, t0, t_step):
    return 100.0 * (t - t0) / t_step if (t_step > 0 and t >= 0) else math.nan


@njit(cache=True, error_model="numpy", _nrt=False)
def step_row(Q, end_obs, start_obs, P, valid, out):
    """Step i from its snapshot Q, the observation where it ended and apex i, into out;
    P[P_C] is the damping of its stance (the plant sets the next step's after the apex)."""
    t0 = Q[T_APEX]
    t1 = end_obs[O_T]
    t_step = t1 - t0
    t_st = _stance_time(Q, t1)
    bw = P[P_M] * P[P_G]
    mean_step, mean_stance = step_means(Q, t1)
    out[R_STEP] = Q[STEP]
    out[R_VALID] = 1.0 if valid else 0.0
    out[R_TAKEOFF_REASON] = Q[TO_REASON]
    out[R_T_APEX] = t0
    out[R_STEP_TIME] = t_step
    out[R_STEP_LENGTH] = end_obs[O_X] - start_obs[O_X]
    out[R_STANCE_TIME] = t_st
    out[R_STANCE_START_PCT] = _pct(Q[T_TD], t0, t_step)
    out[R_STANCE_END_PCT] = _pct(Q[T_TO], t0, t_step)
    out[R_DUTY_FACTOR] = t_st / (2.0 * t_step) if t_step > 0 else math.nan
    out[R_APEX_X] = start_obs[O_X]
    out[R_APEX_Y] = start_obs[O_Y]
    out[R_APEX_HEIGHT] = start_obs[O_Y] - Q[GROUND]
    out[R_APEX_X_DOT] = start_obs[O_XD]
    out[R_APEX_THETA] = start_obs[O_TH]
    out[R_APEX_THETA_DOT] = start_obs[O_THD]
    out[R_THETA_TD] = Q[THTD]
    out[R_R_VP] = Q[RVP]
    out[R_THETA_VP] = Q[THVP]
    out[R_MEAN_THETA_STEP] = mean_step
    out[R_MEAN_THETA_STANCE] = mean_stance
    out[R_PEAK_GRF_Y_BW] = Q[PEAK_FY] / bw
    out[R_PEAK_GRF_X_BW] = Q[PEAK_FX] / bw
    out[R_MIN_GRF_X_BW] = Q[MIN_FX] / bw
    out[R_MEAN_GRF_Y_BW] = Q[IMP_Y] / t_st / bw if t_st > 0 else 0.0
    out[R_IMPULSE_Y] = Q[IMP_Y]
    out[R_IMPULSE_BRAKING] = Q[IMP_XNEG]
    out[R_IMPULSE_PROPULSIVE] = Q[IMP_XPOS]
    out[R_WORK_SPRING_POS] = Q[W_SP_POS]
    out[R_WORK_SPRING_NEG] = Q[W_SP_NEG]
    out[R_WORK_DAMPER] = Q[W_DP]
    out[R_WORK_HIP_POS] = Q[W_HIP_POS]
    out[R_WORK_HIP_NEG] = Q[W_HIP_NEG]
    out[R_ENERGY] = mechanical_energy(end_obs, P[P_M], P[P_J], P[P_G], P[P_K], P[P_L0])
    out[R_GROUND_HEIGHT] = Q[GROUND]
    out[R_LEG_DAMPING] = P[P_C]
