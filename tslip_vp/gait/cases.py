"""The paper's cases: 32 single step-downs and 16 downhill runs, as scenarios.

A case starts on its level gait (config/gaits.yaml). Step-down: the ground
drops by h at step I_SD; the controller perceives it at that apex (the APEX
event carries the new ground) and adds its step offsets there. Downhill:
from step I_SD on the ground drops by h at every apex; the controller commands the leg
damping from its estimate of the ground change per step (the mean over the last
DOWNHILL_SLOPE_WINDOW apexes), so it rises from the level value to the downhill gait's.

Recovered: the project's one criterion, distribution.recovery (the robustness grid and
the schedule tuner judge by it too), with the last ground change at I_SD and HOLD_FOR
steps held: from step I_SD + 50 on, for 500 steps, the apex speed is within 1 % and the
mean trunk pitch within 1 deg of the initial (pre-perturbation) equilibrium; downhill,
of the downhill gait (the level gait's speed and mean pitch: library.py). What is the
cases' own is only the cost the case tuner minimises (`outcome`).

A case runs with its own tuned gains (its file in config/cases/, `scenario_for`) or with
the gain schedule (`schedule_scenario`: the schedule's gains at the case's speed on its
level gait), on the same terrain, start and criterion.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Dict, List, Optional

import numpy as np

from ..core.engine import Engine, Scenario
from ..core.params import (OFFSET_DROP_SCALE, OFFSETS, ApexState, ControllerParams,
                           ModelParams, SimParams)
from ..core.terrain import Terrain
from .library import DROPS, R_VP, SPEEDS, gait_key

I_SD = 3                    # the perturbed step
RECOVER_WITHIN = 50         # steps after I_SD
HOLD_FOR = 500              # ... and still recovered this many steps later
# downhill: the controller's estimate of the ground change per step, which its damping
# follows, is the mean over this many apexes: a downhill ramps the damping up linearly
# over 5 steps (what the plant's damping schedule did before damping became a command)
DOWNHILL_SLOPE_WINDOW = 5
SPEED_TOL = 0.01            # relative
PITCH_TOL = math.radians(1.0)

# a case's gains; the offsets are tuned as their value at the case's drop (the paper's
# r'_vp, theta'_vp) and shipped as offset functions proportional to the perceived drop
STEP_DOWN_GAINS = ("k_y", "k_xdot0", "k_xdot", "k_theta", "k_theta_bar", "k_r", "k_theta_vp",
                   "r_vp_offset", "theta_vp_offset")
DOWNHILL_GAINS = STEP_DOWN_GAINS[:7]
# the smallest extension beyond the paper's structure, tried only where the paper's
# fails: a touch-down-angle offset and a damping boost (commanded by the controller) for
# the step-down step
EXTENSION_GAINS = ("theta_td_offset", "leg_damping_offset")


@dataclass(frozen=True)
class Case:
    kind: str               # 'step_down' | 'downhill'
    vp_type: str
    speed: float            # m/s
    height: float           # drop in m (> 0): the step height, or the drop per step

    @property
    def name(self) -> str:
        k = "sd" if self.kind == "step_down" else "dh"
        return f"{k}_{self.vp_type}_{self.speed:.0f}ms_{self.height * 100:.0f}cm"

    @property
    def gains(self):
        return STEP_DOWN_GAINS if self.kind == "step_down" else DOWNHILL_GAINS

    @property
    def n_steps(self) -> int:
        return I_SD + RECOVER_WITHIN + HOLD_FOR


def step_down_cases() -> List[Case]:
    return [Case("step_down", vp, v, abs(h)) for vp in ("vp_a", "vp_b") for v in SPEEDS
            for h in DROPS]


def downhill_cases() -> List[Case]:
    return [Case("downhill", "vp_b", v, abs(h)) for v in SPEEDS for h in DROPS]


def all_cases() -> List[Case]:
    return step_down_cases() + downhill_cases()


def case_by_name(name: str) -> Case:
    for c in all_cases():
        if c.name == name:
            return c
    raise KeyError(f"no case named {name!r}; cases look like {all_cases()[0].name!r}")


def level_record(case: Case, lib: dict) -> dict:
    return lib[gait_key(case.vp_type, case.speed)]


def target_record(case: Case, lib: dict) -> dict:
    """The gait a recovered run settles on: the level one, or the downhill gait."""
    if case.kind == "step_down":
        return level_record(case, lib)
    rec = lib[gait_key("vp_b", case.speed, -case.height)]
    if "error" in rec:
        raise KeyError(rec["error"])
    return rec


def offset_function(value: float, drop: float) -> tuple:
    """The offset function (coefficients) proportional to the perceived drop that equals
    `value` at a drop of `drop` metres (> 0)."""
    return (value * OFFSET_DROP_SCALE / drop, 0.0, 0.0)


def on_gait(cp: ControllerParams, rec: dict, r_vp: Optional[float] = None) -> ControllerParams:
    """cp's gains on the gait `rec` (a library record): the targets and the step-0 command
    are the gait's; r_vp, if given, is the radius of the gait the run settles on."""
    theta_des = rec["mean_theta_step"]
    # the VP-angle law holds theta_vp at the gait's value when the stance mean is the gait's
    theta_vp_des = rec["theta_vp"] - cp.k_theta_vp * (theta_des - rec["mean_theta_stance"])
    return dataclasses.replace(cp, vp_type=rec["vp_type"], r_vp=rec["r_vp"] if r_vp is None else r_vp,
                               theta_vp=theta_vp_des, theta_td=rec["theta_td"],
                               xdot_des=rec["speed"], theta_des=theta_des)


def controller_for(case: Case, lib: dict, gains: Dict[str, float]) -> ControllerParams:
    """The case's controller: its gains, its offsets as values at its drop; downhill, the
    damping that reaches the downhill gait's c at the downhill's ground change per step."""
    offs = OFFSETS + ("leg_damping_offset",)
    laws = {k: float(v) for k, v in gains.items() if k not in offs}
    offsets = {k: offset_function(float(gains[k]), case.height) for k in offs if k in gains}
    if "leg_damping_offset" in offsets:                  # the extension: the drop step only
        offsets["leg_damping_offset"] = offset_function(abs(gains["leg_damping_offset"]),
                                                        case.height)
    if case.kind == "downhill":
        c_dh, c0 = target_record(case, lib)["c"], level_record(case, lib)["c"]
        offsets["leg_damping_offset"] = offset_function(c_dh - c0, case.height)
        laws["slope_window"] = DOWNHILL_SLOPE_WINDOW
    # the radius of the gait the run settles on (downhill at 3 m/s, 40 cm: -0.25 m)
    return on_gait(ControllerParams(vp_type=case.vp_type, **laws, **offsets),
                   level_record(case, lib), r_vp=target_record(case, lib)["r_vp"])


def terrain_of(case: Case) -> Terrain:
    """The case's ground: a drop of h at apex I_SD, or h per apex from I_SD on."""
    if case.kind == "step_down":
        return Terrain(kind="step_down", step_height=-case.height, i_sd=I_SD)
    return Terrain(kind="downhill", drop_per_step=-case.height, i_start=I_SD)


def scenario_for(case: Case, lib: dict, gains: Dict[str, float],
                 sim: SimParams = SimParams(), n_steps: Optional[int] = None) -> Scenario:
    """The case with its own gains (what its file in config/cases/ holds)."""
    lv = level_record(case, lib)
    return Scenario(model=ModelParams(c=lv["c"]), sim=sim, terrain=terrain_of(case),
                    initial=ApexState(**lv["initial"]),
                    controller=controller_for(case, lib, gains), n_steps=n_steps or case.n_steps)


def schedule_scenario(case: Case, lib: dict, schedule) -> Scenario:
    """The case run by a gain schedule (schedule.Schedule): its gains at the case's speed
    on the case's level gait, the case's terrain and steps (ScheduleError if it does not
    cover the case's VP type and speed)."""
    from .schedule import scenario
    return scenario(case.vp_type, case.speed, terrain_of(case), case.n_steps, schedule,
                    gait=level_record(case, lib))


@dataclass
class Outcome:
    """How one run of a case went."""
    cost: float
    recovered: bool
    steps_to_recover: int       # steps after I_SD until it stays within bounds (-1: never)
    steps_run: int
    status: str
    worst_late: float           # largest normalised error from I_SD + 50 on (1 = at the bound)


def evaluate(case: Case, lib: dict, gains: Dict[str, float], rho: float = 0.0,
             sim: SimParams = SimParams(), full: bool = False, keep=None) -> Outcome:
    """Run the case with these gains and score it (lower is better).

    Unless `full`, a run that has not recovered 60 steps after the perturbation is
    stopped there: it cannot pass, and the tuner needs no more of it.
    """
    return score(case, scenario_for(case, lib, gains, sim), target_record(case, lib), rho,
                 full, keep)


def score(case: Case, sc: Scenario, target: dict, rho: float = 0.0, full: bool = False,
          keep=None) -> Outcome:
    """Run a case's scenario (e.g. loaded from its shipped file) and score it."""
    from .distribution import errors
    eng = Engine(sc)
    x_dot, theta = [], []
    fell = False
    for r in eng.steps():
        if keep is not None:
            keep(r)
        if not r.valid:
            fell = True
            break
        x_dot.append(r.apex_x_dot)
        theta.append(r.mean_theta_step)
        if not full and r.step - I_SD == RECOVER_WITHIN + 10:
            late = slice(I_SD + RECOVER_WITHIN, None)
            if errors(x_dot[late], theta[late], case.speed, target["mean_theta_step"]).max() > 1.0:
                break
    return outcome(case, x_dot, theta, fell, eng.plant.status, target, rho)


def outcome(case: Case, x_dot, mean_theta, fell: bool, fall_status: str, target: dict,
            rho: float = 0.0) -> Outcome:
    """Score a run from the apex speed and mean pitch of its valid steps (from step 0);
    fell: a fall or the damping limit ended it (with status fall_status). Recovered as
    distribution.recovery decides (the last change at I_SD, HOLD_FOR steps held); the cost
    is the case tuner's."""
    from .distribution import errors, recovery
    n_after = case.n_steps - I_SD
    e = errors(x_dot, mean_theta, case.speed, target["mean_theta_step"])
    rec = recovery(e, I_SD, HOLD_FOR, fell)
    post = e[I_SD:]
    track = float(np.mean(np.minimum(post[:RECOVER_WITHIN], 100.0) ** 2)) if len(post) else 1e4
    if fell:
        cost = 1e4 + 1e4 * (1.0 - len(post) / n_after)
    else:
        cost = track / 100.0 + (0.0 if rec.recovered else 100.0 + min(rec.worst_late, 1e3))
        if rec.recovered:
            cost += rec.steps_to_recover / RECOVER_WITHIN
    cost += 1e3 * max(0.0, rho - 0.99)
    status = fall_status if fell else ("completed" if len(e) >= case.n_steps else "stopped")
    return Outcome(cost, rec.recovered, rec.steps_to_recover, len(e), status, rec.worst_late)
