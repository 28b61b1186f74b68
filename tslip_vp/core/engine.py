"""Plant, controller and the in-process engine that runs them together.

`Plant` and `Controller` are what the ROS nodes wrap: the plant integrates one
control tick at a time (`tick`), the controller answers each tick with a hip
torque (`hip_torque`) and each apex with a touch-down command (`on_apex`).
`Engine` runs both in-process: in sampled mode through the compiled loop
`kernel.run_sampled`, which performs exactly the calls a lockstep DDS run
performs, so the two give the same floats.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Iterator, List, Optional

import numpy as np

from . import kernel as K
from . import layout as L
from .apex import ApexInfo, ApexLaws, Command
from .metrics import StepResult, step_means, step_result
from .params import (ApexState, ControllerParams, ModelParams, ParameterError, SimParams,
                     pack_params)
from .terrain import Terrain
from .vp import sampled_hip_torque


class CommandRefused(ValueError):
    """A command the plant will not integrate (NaN/inf, beyond the torque limit, wrong time)."""


class CommandTooLate(CommandRefused):
    """A touch-down command that can no longer act: its foot has touched down, or its angle
    would put the foot below the ground."""


@dataclass(frozen=True)
class Event:
    type: int                  # layout.EV_*
    reason: int                # layout.R_*
    tick: int                  # the tick whose interval (tick-1, tick] holds the event
    obs: np.ndarray            # observation at the event instant (layout.O_*)
    apex: Optional[ApexInfo] = None       # APEX only
    step_result: Optional[StepResult] = None   # APEX (finished step) and terminal events

    @property
    def name(self) -> str:
        return L.EVENT_NAMES[self.type]

    @property
    def time(self) -> float:
        return float(self.obs[L.O_T])

    @property
    def terminal(self) -> bool:
        return self.type in (L.EV_FALL, L.EV_DAMPING)


def apex_info_from_obs(obs, mean_step, mean_stance, thd_to) -> ApexInfo:
    return ApexInfo(step=int(obs[L.O_STEP]), y=float(obs[L.O_Y]), x_dot=float(obs[L.O_XD]),
                    theta=float(obs[L.O_TH]), theta_dot=float(obs[L.O_THD]),
                    ground=float(obs[L.O_GROUND]), mean_theta_step=mean_step,
                    mean_theta_stance=mean_stance, theta_dot_takeoff=thd_to)


class Plant:
    """The TSLIP plant, one control tick at a time (or one step in continuous mode)."""

    def __init__(self, model: ModelParams, sim: SimParams, terrain: Terrain, initial: ApexState,
                 command: Optional[Command] = None):
        """Without a command the plant starts awaiting the touch-down command for step 0
        (what the plant node does: the controller sends it in answer to tick 0). The leg
        damping of a step is its command's (the model's c where a command leaves it None)."""
        self.model, self.sim, self.terrain = model, sim, terrain
        self.P = pack_params(model, sim)
        self.S = np.zeros(L.N_S)
        self.Q = np.zeros(L.N_S)
        self.E = np.zeros((L.MAX_EVENTS, L.N_E))
        self.W = K.work_arrays()
        self._obs = np.zeros(L.N_O)
        S = self.S
        S[L.X], S[L.Y], S[L.TH] = initial.x, initial.y, initial.theta
        S[L.XD], S[L.YD], S[L.THD] = initial.x_dot, 0.0, initial.theta_dot
        S[L.GROUND], S[L.GROUND_NEXT] = terrain.ground(0), terrain.ground(1)
        S[L.DESC] = 1.0          # the run starts at apex 0
        S[L.T_TD] = S[L.T_TO] = -1.0
        S[L.TO_REASON] = L.R_NONE
        if command is not None:
            self._set_command(command)
        else:
            S[L.AWAIT] = 1.0
        self.k = 0               # tick index: S[T] == k * period in sampled mode
        self.status = "running"  # 'running' | 'fall' | 'damping_limit' | 'error'
        self.reason = ""
        self._apex_obs = self.observation()

    @classmethod
    def from_scenario(cls, sc: "Scenario", command: Optional[Command] = None) -> "Plant":
        """The plant a scenario describes (model, sim, terrain, initial apex)."""
        return cls(sc.model, sc.sim, sc.terrain, sc.initial, command)

    # -- commands ---------------------------------------------------------
    def _set_command(self, c: Command):
        K.set_command(self.S, c.theta_td, c.r_vp, c.theta_vp, c.vp_frame)
        # the damper acts in stance only: the step's damping, set in its flight
        self.P[L.P_C] = self.model.c if c.leg_damping is None else c.leg_damping

    @property
    def awaiting_command(self) -> bool:
        """True from an apex until the touch-down command for the new step is applied."""
        return self.S[L.AWAIT] > 0.5

    @property
    def step(self) -> int:
        return int(self.S[L.STEP])

    @property
    def done(self) -> bool:
        return self.status != "running"

    def validate_command(self, c: Command):
        for name in ("theta_td", "r_vp", "theta_vp"):
            v = getattr(c, name)
            if not math.isfinite(v):
                raise CommandRefused(f"touch-down command {name} = {v!r} is not finite")
        if not 0.0 < c.theta_td < math.pi:
            raise CommandRefused(f"touch-down command theta_td = {c.theta_td!r} is outside (0, pi)")
        if c.r_vp == 0.0:
            raise CommandRefused("touch-down command r_vp = 0.0 puts the VP on the CoM")
        if c.leg_damping is not None and not (math.isfinite(c.leg_damping) and c.leg_damping >= 0.0):
            raise CommandRefused(f"touch-down command leg_damping = {c.leg_damping!r} is not "
                                 "a finite value >= 0")
        if c.vp_frame not in (L.FRAME_BODY, L.FRAME_WORLD):
            raise CommandRefused(f"touch-down command vp_frame = {c.vp_frame!r} is unknown")
        if c.step != self.step:
            raise CommandRefused(f"touch-down command is for step {c.step}, the plant is at step {self.step}")

    def apply_command(self, c: Command):
        """Apply the touch-down command for the step that began at the last apex."""
        if not self.awaiting_command:
            raise CommandRefused(f"no touch-down command is due (step {self.step})")
        self.validate_command(c)
        self._set_command(c)

    def replace_command(self, c: Command):
        """Put a touch-down command in force during the flight it is for, after another one
        was applied (realtime: the previous step's command was held at the apex tick and this
        step's own one arrives later). Until touch-down the angle only decides where the foot
        meets the ground, so the touch-down and all after it are those of a command applied
        at the apex. CommandTooLate after the touch-down, or if the foot of the new angle is
        not above the ground now (applying it would be a trip, not a touch-down)."""
        self.validate_command(c)
        S = self.S
        if self.awaiting_command or self.done or S[L.PHASE] > 0.5 or S[L.DESC] < 0.5:
            raise CommandTooLate(f"touch-down command for step {c.step} arrived after the "
                                 f"touch-down (tick {self.k})")
        probe = S.copy()
        probe[L.THTD] = c.theta_td
        # the kernel's own touch-down event function (foot height above the ground)
        clearance = K._flight_g(0, probe, self.P, 0.0)
        if not clearance > 0.0:
            raise CommandTooLate(f"touch-down command theta_td = {c.theta_td!r} would put the "
                                 f"foot {-clearance:.4f} m below the ground (tick {self.k})")
        self._set_command(c)

    def validate_torque(self, tau: float):
        if not math.isfinite(tau):
            raise CommandRefused(f"hip torque {tau!r} is not finite")
        if abs(tau) > self.sim.tau_max:
            raise CommandRefused(f"hip torque {tau!r} N m exceeds the limit {self.sim.tau_max} N m")

    # -- integration ------------------------------------------------------
    def observation(self) -> np.ndarray:
        K.observe(self.S, self.P, self._obs)
        return self._obs.copy()

    def tick(self, tau: float) -> List[Event]:
        """Integrate tick k -> k+1 with the hip torque held at tau (sampled mode)."""
        if self.done:
            raise CommandRefused(f"the episode has ended ({self.status}: {self.reason})")
        if self.awaiting_command:
            raise CommandRefused(f"the touch-down command for step {self.step} has not been applied")
        self.validate_torque(tau)
        n = K.tick(self.S, self.P, self.Q, self.E, self.W, (self.k + 1) * self.sim.period, tau)
        self.k += 1
        return self._events(n)

    def run_sampled(self, max_ticks: int, rec: Optional[np.ndarray] = None):
        """Compiled plant + sampled VP law until the next event; returns (events, n_rec)."""
        if rec is None:
            rec = _NO_REC
        self.k, n, n_rec = K.run_sampled(self.S, self.P, self.Q, self.E, self.W, self.sim.period,
                                         self.k, max_ticks, self._obs, rec)
        if n < 0:
            tau = sampled_hip_torque(self._obs, self.S[L.RVP], self.S[L.THVP],
                                     self.S[L.VPFRAME], self.P[L.P_DH])
            try:
                self.validate_torque(float(tau))
            except CommandRefused as e:
                self.status, self.reason = "error", str(e)
            return [], n_rec
        return self._events(n), n_rec

    def advance_continuous(self) -> List[Event]:
        """Continuous mode: integrate to the next apex (or the end of the episode)."""
        t_end = self.S[L.T] + self.sim.t_step_max + 1.0
        n = K.advance(self.S, self.P, self.Q, self.E, self.W, t_end, True)
        return self._events(n)

    def _events(self, n: int) -> List[Event]:
        out = []
        for j in range(min(n, L.MAX_EVENTS)):
            row = self.E[j]
            etype, reason = int(row[L.E_TYPE]), int(row[L.E_REASON])
            obs = row[L.E_OBS:].copy()
            apex = res = None
            if etype == L.EV_APEX:
                mean_step, mean_stance = step_means(self.Q, obs[L.O_T])
                apex = apex_info_from_obs(obs, mean_step, mean_stance, float(self.Q[L.THD_TO]))
                res = step_result(self.Q, obs, self._apex_obs, self.model, valid=True,
                                  c=float(self.P[L.P_C]))
                self._apex_obs = obs
                # the ground that becomes current at the apex after this one
                self.S[L.GROUND_NEXT] = self.terrain.ground(int(obs[L.O_STEP]) + 1)
            elif etype in (L.EV_FALL, L.EV_DAMPING):
                self.Q[:] = self.S
                res = step_result(self.Q, obs, self._apex_obs, self.model, valid=False,
                                  c=float(self.P[L.P_C]))
                self.status = "fall" if etype == L.EV_FALL else "damping_limit"
                self.reason = L.REASON_NAMES[reason]
            out.append(Event(etype, reason, self.k, obs, apex, res))
        return out


_NO_REC = np.zeros((0, L.N_O))


class Controller:
    """VP controller: the sampled hip law every tick, the apex laws every apex."""

    def __init__(self, cp: ControllerParams, d_hip: float, initial_obs: np.ndarray,
                 leg_damping: float):
        """d_hip, leg_damping: the robot's (the model's d_hip and level damping c)."""
        self.cp, self.d_hip = cp, d_hip
        apex0 = apex_info_from_obs(initial_obs, float(initial_obs[L.O_TH]),
                                   float(initial_obs[L.O_TH]), float(initial_obs[L.O_THD]))
        self.laws = ApexLaws(cp, apex0, leg_damping)

    @property
    def command(self) -> Command:
        """The command in force: for step 0 the configured initial one, later the apex laws'."""
        return self.laws.command

    def hip_torque(self, obs: np.ndarray) -> float:
        c = self.laws.command
        return float(sampled_hip_torque(obs, c.r_vp, c.theta_vp, c.vp_frame, self.d_hip))

    def on_apex(self, apex: ApexInfo) -> Command:
        return self.laws.on_apex(apex)


@dataclass(frozen=True)
class Scenario:
    model: ModelParams = ModelParams()
    sim: SimParams = SimParams()
    terrain: Terrain = Terrain()
    initial: ApexState = ApexState()
    controller: ControllerParams = ControllerParams()
    n_steps: int = 20

    def __post_init__(self):
        if isinstance(self.n_steps, bool) or not isinstance(self.n_steps, int) or self.n_steps < 1:
            raise ParameterError(f"parameter 'n_steps' = {self.n_steps!r} must be an integer >= 1")


@dataclass
class RunSummary:
    status: str                  # 'completed' | 'fall' | 'damping_limit' | 'error'
    reason: str
    steps: int                   # completed steps
    sim_time: float
    ticks: int


class Engine:
    """Plant + controller in one process. `steps()` streams per-step results."""

    def __init__(self, scenario: Scenario, on_event: Optional[Callable[[Event], None]] = None,
                 on_ticks: Optional[Callable[[np.ndarray], None]] = None, record_ticks: int = 4096):
        """on_event is called with every event; on_ticks with blocks of tick observations
        (sampled mode, blocks of at most record_ticks rows): the state of every tick as the
        plant node publishes it, i.e. before the touch-down command answering it."""
        self.scenario = sc = scenario
        self.plant = Plant.from_scenario(sc)
        self._obs0 = self.plant.observation()        # tick 0, before any command
        self.controller = Controller(sc.controller, sc.model.d_hip, self._obs0, sc.model.c)
        self.plant.apply_command(self.controller.command)
        self.summary: Optional[RunSummary] = None
        self.on_event, self.on_ticks = on_event, on_ticks
        self._rec = np.zeros((record_ticks, L.N_O)) if on_ticks is not None else None
        self._pending: Optional[ApexInfo] = None     # the apex that ended the last steps()

    def _apply(self, apex: ApexInfo):
        try:
            self.plant.apply_command(self.controller.on_apex(apex))
        except CommandRefused as e:
            self.plant.status, self.plant.reason = "error", str(e)

    def steps(self, n_steps: Optional[int] = None) -> Iterator[StepResult]:
        n_steps = self.scenario.n_steps if n_steps is None else n_steps
        plant = self.plant
        sampled = self.scenario.sim.mode == "sampled"
        done_steps = 0
        status, reason = "completed", ""
        if self.on_ticks is not None and plant.k == 0 and sampled:
            self.on_ticks(self._obs0[None, :].copy())
        if self._pending is not None:                # continue a run that stopped at an apex
            self._apply(self._pending)
            self._pending = None
        # a step needs at most t_step_max / period ticks; bound each call by that
        max_ticks = int(self.scenario.sim.t_step_max * self.scenario.sim.control_rate) + 2
        while done_steps < n_steps and not plant.done:
            if sampled:
                events, n_rec = plant.run_sampled(max_ticks, self._rec)
                if n_rec and self.on_ticks is not None:
                    self.on_ticks(self._rec[:n_rec].copy())
            else:
                events = plant.advance_continuous()
            for ev in events:
                if self.on_event is not None:
                    self.on_event(ev)
                if ev.type == L.EV_APEX:
                    done_steps += 1
                    yield ev.step_result
                    if done_steps < n_steps:
                        self._apply(ev.apex)
                    else:                            # as the plant node: no command after the last step
                        self._pending = ev.apex
                elif ev.terminal:
                    yield ev.step_result
        if plant.done:
            status, reason = plant.status, plant.reason
        self.summary = RunSummary(status, reason, done_steps, float(plant.S[L.T]), plant.k)

    def run(self, n_steps: Optional[int] = None) -> List[StepResult]:
        return list(self.steps(n_steps))
