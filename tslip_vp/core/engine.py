"""Plant, controller and the in-process engine that runs them together.

`Plant` and `Controller` are what the ROS nodes wrap: the plant integrates one
control tick at a time (`tick`), the controller answers each tick with a hip
torque (`hip_torque`) and each apex with a touch-down command (`on_apex`).
`Engine` runs both in-process, one scenario, streaming its steps; `batch.simulate`
runs many. Both go through `kernel.run_batch` (the engine is a batch of one): in
sampled mode it performs, tick by tick, exactly the calls a lockstep DDS run
performs, so all of them give the same floats.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Callable, Dict, Iterator, List, Optional

import numpy as np

from . import kernel as K
from . import layout as L
from .apex import ApexInfo, ApexLaws, Command
from .metrics import N_R, StepResult, R_MEAN_THETA_STANCE, R_MEAN_THETA_STEP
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


def apex_info_from_obs(obs, mean_step, mean_stance, thd_to, ground: bool = True) -> ApexInfo:
    """ground False: as a plant without ground sensing reports it (ground NaN)."""
    o = obs.tolist()
    return ApexInfo(int(o[L.O_STEP]), o[L.O_Y], o[L.O_XD], o[L.O_TH], o[L.O_THD],
                    o[L.O_GROUND] if ground else math.nan, mean_step, mean_stance, thd_to)


class Block:
    """The kernel arrays of a batch of plants, one row (or row block) per member."""

    def __init__(self, n: int):
        self.S = np.zeros((n, L.N_S))
        self.P = np.zeros((n, L.N_P))
        self.Q = np.zeros((n, L.N_S))
        self.E = np.zeros((n, L.MAX_EVENTS, L.N_E))
        self.A = np.zeros((n, L.N_O))              # observation at the apex that began the step
        self.R = np.zeros((n, 2, N_R))             # result rows of this call (apex, terminal)
        self.I = np.zeros((n, L.N_I), dtype=np.int64)
        self.W = K.work_arrays()                   # scratch, shared: members run one by one

    def run(self, rec: np.ndarray):
        K.run_batch(self.S, self.P, self.Q, self.E, self.W, self.A, self.I, self.R, rec)


_NO_REC = np.zeros((0, L.N_O))


_COMMAND_FAULTS = {
    K.CMD_THTD_NOT_FINITE: lambda c, p: f"touch-down command theta_td = {c.theta_td!r} is not finite",
    K.CMD_RVP_NOT_FINITE: lambda c, p: f"touch-down command r_vp = {c.r_vp!r} is not finite",
    K.CMD_THVP_NOT_FINITE: lambda c, p: f"touch-down command theta_vp = {c.theta_vp!r} is not finite",
    K.CMD_THTD_RANGE: lambda c, p: f"touch-down command theta_td = {c.theta_td!r} is outside (0, pi)",
    K.CMD_RVP_ZERO: lambda c, p: "touch-down command r_vp = 0.0 puts the VP on the CoM",
    K.CMD_DAMPING: lambda c, p: (f"touch-down command leg_damping = {c.leg_damping!r} is not "
                                 "a finite value >= 0"),
    K.CMD_FRAME: lambda c, p: f"touch-down command vp_frame = {c.vp_frame!r} is unknown",
    K.CMD_STEP: lambda c, p: f"touch-down command is for step {c.step}, the plant is at step {p.step}",
}


class Plant:
    """The TSLIP plant, one control tick at a time (or one step in continuous mode)."""

    def __init__(self, model: ModelParams, sim: SimParams, terrain: Terrain, initial: ApexState,
                 command: Optional[Command] = None, block: Optional[Block] = None,
                 row: int = 0):
        """Without a command the plant starts awaiting the touch-down command for step 0
        (what the plant node does: the controller sends it in answer to tick 0). The leg
        damping of a step is its command's (the model's c where a command leaves it None).
        block, row: keep the kernel arrays in that row of a Block (batch.simulate)."""
        self.model, self.sim, self.terrain = model, sim, terrain
        self.block = block if block is not None else Block(1)
        self.row = row
        b = self.block
        self.S, self.P, self.Q, self.E = b.S[row], b.P[row], b.Q[row], b.E[row]
        self.A, self.R, self._I = b.A[row], b.R[row], b.I[row]
        self.W = b.W
        # the same memory as Python numbers: the per-tick reads and writes of the plant node
        # (tick index, phase flags) without a numpy scalar each
        self._Sv, self._Iv = memoryview(self.S), memoryview(self._I)
        self.P[:] = pack_params(model, sim)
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
        self._I[L.I_TICKS] = 0   # tick index k: S[T] == k * period in sampled mode
        # a step needs at most t_step_max / period ticks
        self._I[L.I_MAXTICKS] = int(sim.t_step_max * sim.control_rate) + 2
        self.status = "running"  # 'running' | 'fall' | 'damping_limit' | 'error'
        self.reason = ""
        K.observe(S, self.P, self.A)     # apex 0 begins step 0

    @classmethod
    def from_scenario(cls, sc: "Scenario", command: Optional[Command] = None,
                      block: Optional[Block] = None, row: int = 0) -> "Plant":
        """The plant a scenario describes (model, sim, terrain, initial apex)."""
        return cls(sc.model, sc.sim, sc.terrain, sc.initial, command, block=block, row=row)

    @property
    def k(self) -> int:
        """Tick index: S[T] == k * period in sampled mode."""
        return self._Iv[L.I_TICKS]

    @k.setter
    def k(self, value: int):
        self._Iv[L.I_TICKS] = value

    # -- commands ---------------------------------------------------------
    def _set_command(self, c: Command):
        K.set_command(self.S, c.theta_td, c.r_vp, c.theta_vp, c.vp_frame)
        # the damper acts in stance only: the step's damping, set in its flight
        self.P[L.P_C] = self.model.c if c.leg_damping is None else c.leg_damping

    @property
    def awaiting_command(self) -> bool:
        """True from an apex until the touch-down command for the new step is applied."""
        return self._Sv[L.AWAIT] > 0.5

    @property
    def step(self) -> int:
        return int(self._Sv[L.STEP])

    @property
    def done(self) -> bool:
        return self.status != "running"

    def validate_command(self, c: Command):
        """CommandRefused, saying why, for a command the plant does not apply (the batch
        kernel's rule: kernel.command_fault)."""
        try:
            values = (float(c.theta_td), float(c.r_vp), float(c.theta_vp),
                      0.0 if c.leg_damping is None else float(c.leg_damping), float(c.vp_frame))
            step = int(c.step) if c.step == int(c.step) else -1      # -1: no plant's step
        except (TypeError, ValueError, OverflowError):
            raise CommandRefused(f"touch-down command {c!r} has a field that is not a "
                                 "number") from None
        fault = K.command_fault(*values, step, self.step)
        if fault != K.CMD_OK:
            raise CommandRefused(_COMMAND_FAULTS[fault](c, self))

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
        K.set_command(probe, c.theta_td, c.r_vp, c.theta_vp, c.vp_frame)
        # the kernel's own touch-down event function (foot height above the ground)
        clearance = K.touchdown_clearance(probe, self.P)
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
        return self.blind(self._obs.copy())

    def observation_values(self) -> list:
        """observation() as a list of floats, no array made (the plant node's per-tick path)."""
        K.observe(self.S, self.P, self._obs)
        o = self._obs.tolist()
        if not self.sim.ground_sensing:          # blind(), on the list
            o[L.O_GROUND] = math.nan
        return o

    def tick(self, tau: float) -> List[Event]:
        """Integrate tick k -> k+1 with the hip torque held at tau (sampled mode)."""
        if self.done:
            raise CommandRefused(f"the episode has ended ({self.status}: {self.reason})")
        if self.awaiting_command:
            raise CommandRefused(f"the touch-down command for step {self.step} has not been applied")
        self.validate_torque(tau)
        k = self.k + 1
        n = K.tick(self.S, self.P, self.Q, self.E, self.W, k * self.sim.period, tau)
        self._Iv[L.I_TICKS] = k
        if not n:
            return []            # most ticks: no event, nothing to close (close_steps of 0)
        self.E[:min(n, L.MAX_EVENTS), L.E_TICK] = k
        return self._closed(n)

    def run_sampled(self, max_ticks: int, rec: Optional[np.ndarray] = None):
        """Compiled plant + sampled VP law until the next event; returns (events, n_rec)."""
        if rec is None:
            rec = _NO_REC
        k, n, n_rec = K.run_sampled(self.S, self.P, self.Q, self.E, self.W, self.sim.period,
                                    self.k, max_ticks, self._obs, rec)
        self.k = k
        if n < 0:
            self._torque_refused()
            return [], n_rec
        self.E[:min(n, L.MAX_EVENTS), L.E_TICK] = k
        return self._closed(n), n_rec

    def advance_continuous(self) -> List[Event]:
        """Continuous mode: integrate to the next apex (or the end of the episode)."""
        t_end = self.S[L.T] + self.sim.t_step_max + 1.0
        n = K.advance(self.S, self.P, self.Q, self.E, self.W, t_end, True)
        self.E[:min(n, L.MAX_EVENTS), L.E_TICK] = self.k
        return self._closed(n)

    def _closed(self, n: int) -> List[Event]:
        """Result rows, plant bookkeeping and the Event objects of n new events."""
        apex, terminal = K.close_steps(self.S, self.P, self.Q, self.E, self.A, self.R, n)
        self._account(n, apex, terminal)
        return self.events(n, apex)

    def _account(self, n: int, apex: int, terminal: int):
        """What the plant does after the kernel closed a step at an apex or ended the run."""
        if apex >= 0:
            step = int(self.S[L.STEP])
            # the ground that becomes current at the apex after this one
            self.S[L.GROUND_NEXT] = self.terrain.ground(step + 1)
        if terminal:
            row = self.E[min(n, L.MAX_EVENTS) - 1]      # close_steps: the last event
            self.status = "fall" if row[L.E_TYPE] == L.EV_FALL else "damping_limit"
            self.reason = L.REASON_NAMES[int(row[L.E_REASON])]

    def _torque_refused(self):
        tau = float(K.sampled_tau(self.S, self.P, self.W))
        try:
            self.validate_torque(tau)
        except CommandRefused as e:
            self.status, self.reason = "error", str(e)

    def apex_info(self) -> ApexInfo:
        """What the apex laws get at the apex that began the current step (as the plant
        reports it: without ground sensing, no ground)."""
        R = self.R
        info = apex_info_from_obs(self.A, float(R[0, R_MEAN_THETA_STEP]),
                                  float(R[0, R_MEAN_THETA_STANCE]), float(self.Q[L.THD_TO]),
                                  self.sim.ground_sensing)
        return info

    def events(self, n: int, apex: int) -> List[Event]:
        """The Event objects of the last call's n events (apex: index of its apex or -1)."""
        out = []
        m = min(n, L.MAX_EVENTS)
        for j in range(m):
            row = self.E[j]
            etype, reason = int(row[L.E_TYPE]), int(row[L.E_REASON])
            obs = row[L.E_OBS:].copy()
            info = res = None
            if j == apex:
                info = self.apex_info()
                res = StepResult.from_row(self.R[0])
            elif etype in (L.EV_FALL, L.EV_DAMPING) and j == m - 1 and self.S[L.DONE] > 0.5:
                res = StepResult.from_row(self.R[1])
            out.append(Event(etype, reason, int(row[L.E_TICK]), self.blind(obs), info, res))
        return out

    def touchdowns(self, n: int) -> List[np.ndarray]:
        """The states (as reported) at the touch-downs among the last call's n events."""
        E = self.E
        return [self.blind(E[j, L.E_OBS:].copy()) for j in range(min(n, L.MAX_EVENTS))
                if E[j, L.E_TYPE] == L.EV_TOUCHDOWN]

    def blind(self, obs: np.ndarray) -> np.ndarray:
        """An observation as a plant without ground sensing reports it (ground NaN)."""
        if not self.sim.ground_sensing:
            obs = np.array(obs, dtype=float)
            obs[..., L.O_GROUND] = math.nan
        return obs


class Controller:
    """VP controller: the sampled hip law every tick, the apex laws every apex."""

    def __init__(self, cp: ControllerParams, d_hip: float, initial_obs: np.ndarray,
                 leg_damping: float):
        """d_hip, leg_damping: the robot's (the model's d_hip and level damping c)."""
        self.cp, self.d_hip = cp, d_hip
        apex0 = apex_info_from_obs(initial_obs, float(initial_obs[L.O_TH]),
                                   float(initial_obs[L.O_TH]), float(initial_obs[L.O_THD]))
        if cp.ground_input != "apex":
            # no ground field is read: 'touchdown' learns the ground at the first touch-down
            apex0 = dataclasses.replace(apex0, ground=0.0)
        self._touchdown_ground: Dict[int, float] = {}    # step -> foot height at its touch-down
        self._ground_known: Optional[float] = None       # the newest ground used
        self.laws = ApexLaws(cp, apex0, leg_damping)

    @property
    def command(self) -> Command:
        """The command in force: for step 0 the configured initial one, later the apex laws'."""
        return self.laws.command

    def hip_torque(self, obs: np.ndarray) -> float:
        c = self.laws.command
        return float(sampled_hip_torque(obs, c.r_vp, c.theta_vp, c.vp_frame, self.d_hip))

    @staticmethod
    def torque_needs_apex(obs: np.ndarray) -> bool:
        """Whether hip_torque(obs) depends on the command the apex laws give next: only in
        stance; in flight the VP law's torque is 0 (vp.sampled_hip_torque), so a node may
        answer a new step's first state (its apex, in flight) before it has run on_apex."""
        return obs[L.O_PHASE] >= 0.5

    @property
    def wants_touchdowns(self) -> bool:
        """Whether on_touchdown uses the touch-downs (the engine skips them otherwise)."""
        return self.cp.ground_input == "touchdown"

    def on_touchdown(self, obs: np.ndarray):
        """A touch-down event (its state): with ground_input 'touchdown' the foot height
        there is the ground of that step, which the apex after it uses (CONVENTIONS.md)."""
        if self.cp.ground_input == "touchdown":
            step, g = int(obs[L.O_STEP]), float(obs[L.O_FY])
            if self._ground_known is None:
                self.laws.reference_ground(g)          # the first touch-down: step 0's
                self._ground_known = g
            self._touchdown_ground[step] = g

    def on_apex(self, apex: ApexInfo) -> Command:
        gi = self.cp.ground_input
        if gi == "touchdown":
            # the ground of the step that just ended (or the last one known); by step, so a
            # touch-down of this new step (realtime: a late command) does not count yet
            known = [k for k in self._touchdown_ground if k < apex.step]
            if known:
                self._ground_known = self._touchdown_ground[max(known)]
                for k in known:
                    del self._touchdown_ground[k]
            g = self._ground_known
            apex = dataclasses.replace(apex, ground=0.0 if g is None else g)
        elif gi == "none":
            apex = dataclasses.replace(apex, ground=0.0)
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
    status: str                  # 'completed' | 'fall' | 'damping_limit' | 'error' | 'stopped'
    reason: str
    steps: int                   # completed steps
    sim_time: float
    ticks: int


class Member:
    """A plant and its controller in a Block row: the per-apex Python part of a run."""

    def __init__(self, sc: Scenario, block: Block, row: int, each_event: bool = False,
                 controller: Optional[Controller] = None):
        """controller: instead of Controller(sc.controller, ...) (e.g. one that perceives
        the ground wrongly); it gets tick 0's observation as its initial apex."""
        self.plant = p = Plant.from_scenario(sc, block=block, row=row)
        self.obs0 = p.observation()          # tick 0, before any command
        self.controller = controller or Controller(sc.controller, sc.model.d_hip, self.obs0,
                                                   sc.model.c)
        p.apply_command(self.controller.command)
        p._I[L.I_ACTIVE] = 1
        p._I[L.I_EACH] = 1 if each_event else 0

    def after_call(self):
        """Plant bookkeeping after a kernel call; returns (apex index, terminal, code)."""
        p = self.plant
        I = p._I.tolist()
        apex, terminal, code = I[L.I_APEX], I[L.I_TERMINAL], I[L.I_CODE]
        p._account(I[L.I_NEV], apex, terminal)
        if code == L.RUN_TORQUE:
            p._torque_refused()
        if self.controller.wants_touchdowns:           # before the apex laws of this call's apex
            for obs in p.touchdowns(I[L.I_NEV]):
                self.controller.on_touchdown(obs)
        return apex, terminal, code

    def command_next(self):
        """Answer the apex that just began the current step (the controller's apex laws)."""
        p = self.plant
        try:
            p.apply_command(self.controller.on_apex(p.apex_info()))
        except CommandRefused as e:
            p.status, p.reason = "error", str(e)

    def summary(self, steps: int, status: Optional[str] = None) -> RunSummary:
        p = self.plant
        if p.done:
            status, reason = p.status, p.reason
        else:
            status, reason = status or "completed", ""
        return RunSummary(status, reason, steps, float(p.S[L.T]), p.k)


def compilable(m: Member) -> bool:
    """Whether kernel.run_members can run this member's steps: the scenario's own VP
    controller on the APEX event's ground (what apex.apex_law computes)."""
    c = m.controller
    return (type(c) is Controller and type(c.laws) is ApexLaws and c.cp.ground_input == "apex"
            and m.plant.sim.ground_sensing
            and "on_apex" not in vars(c) and "on_apex" not in vars(c.laws))   # none replaced


def run_compiled(members: List[Member], n_steps: List[int], bounds=None):
    """Members (a Block's rows, in order; each compilable) each n_steps[b] steps further in
    one kernel call (kernel.run_members: the apex laws, the command check and the terrain
    in its loop), then what Member.after_call and command_next do in Python after the last
    call; the laws' rows C are copied in and back. bounds: per member a batch.StopBounds or
    None. Returns (rows [n, max(n_steps) + 1, N_R] NaN-padded, n_rows, steps, status: per
    member 'completed', 'stopped' or None), as the Python loop of batch.simulate makes them."""
    block, n = members[0].plant.block, len(members)
    width = max(len(m.controller.laws.C) for m in members)
    first = [m.plant.step for m in members]
    C = np.zeros((n, width))
    G = np.zeros((n, max(f + k for f, k in zip(first, n_steps)) + 2))
    B = np.full((n, 5), -1.0)
    for b, m in enumerate(members):
        laws = m.controller.laws.C
        C[b, :len(laws)] = laws
        top = first[b] + n_steps[b] + 2
        G[b, :top] = [m.plant.terrain.ground(i) for i in range(top)]
        if bounds is not None and bounds[b] is not None:
            s = bounds[b]
            B[b] = (s.first, s.speed, s.theta, s.speed_tol, s.pitch_tol)
    rows = np.full((n, max(n_steps) + 1, N_R), np.nan)
    out = np.zeros((n, 3), dtype=np.int64)
    K.run_members(block.S, block.P, block.Q, block.E, block.W, block.A, block.I, block.R,
                  _NO_REC, C, G, np.array(n_steps, dtype=np.int64), B, rows, out)
    status = []
    for b, m in enumerate(members):
        p, laws = m.plant, m.controller.laws
        laws.C[:] = C[b, :len(laws.C)]
        laws.sync()
        I = p._I.tolist()
        end = int(out[b, 2])
        p._account(I[L.I_NEV], -1, I[L.I_TERMINAL])
        if I[L.I_CODE] == L.RUN_TORQUE:
            p._torque_refused()
        if end & K.END_REFUSED:           # the laws' command, refused: the plant says why
            try:
                p.apply_command(laws.command)
                raise AssertionError("the kernel refused a command the plant applies")
            except CommandRefused as e:
                p.status, p.reason = "error", str(e)
        status.append("completed" if end & K.END_COMPLETED else
                      "stopped" if end & K.END_STOPPED else None)
    return rows, out[:, 0].copy(), out[:, 1].tolist(), status


class Engine:
    """Plant + controller in one process. `steps()` streams per-step results; `run()`
    without on_event/on_ticks runs its steps in one kernel call (run_compiled)."""

    def __init__(self, scenario: Scenario, on_event: Optional[Callable[[Event], None]] = None,
                 on_ticks: Optional[Callable[[np.ndarray], None]] = None, record_ticks: int = 4096):
        """on_event is called with every event; on_ticks with blocks of tick observations
        (sampled mode, blocks of at most record_ticks rows): the state of every tick as the
        plant node publishes it, i.e. before the touch-down command answering it."""
        self.scenario = sc = scenario
        self._m = Member(sc, Block(1), 0, each_event=on_event is not None or on_ticks is not None)
        self.plant = self._m.plant
        self._obs0 = self._m.obs0
        self.summary: Optional[RunSummary] = None
        self.on_event = on_event
        self._rec_rows = record_ticks
        self._rec = _NO_REC
        self.record(on_ticks)
        self._pending = False        # the last steps() ended at an apex not answered yet
        self._steps_done = 0         # over every steps() call so far

    def record(self, on_ticks: Optional[Callable[[np.ndarray], None]]):
        """Give the ticks of the steps to come to on_ticks (None: to nobody), e.g. only
        around a perturbation. The run is the same, bit for bit, recorded or not."""
        self.on_ticks = on_ticks
        if on_ticks is None:
            self._rec = _NO_REC
        elif not len(self._rec):
            self._rec = np.zeros((self._rec_rows, L.N_O))
        self.plant._I[L.I_EACH] = 1 if self.on_event is not None or on_ticks is not None else 0

    @property
    def controller(self) -> Controller:
        return self._m.controller

    @controller.setter
    def controller(self, c: Controller):
        """Another controller for the steps to come (its command for step 0 must be the
        scenario's: that one is in force already)."""
        self._m.controller = c

    def steps(self, n_steps: Optional[int] = None) -> Iterator[StepResult]:
        n_steps = self.scenario.n_steps if n_steps is None else n_steps
        m, plant = self._m, self.plant
        sampled = self.scenario.sim.mode == "sampled"
        done_steps = 0
        if self.on_ticks is not None and plant.k == 0 and sampled:
            self.on_ticks(self._obs0[None, :].copy())
        if self._pending:                            # continue a run that stopped at an apex
            m.command_next()
            self._pending = False
        block = plant.block
        while done_steps < n_steps and not plant.done:
            block.run(self._rec)
            apex, terminal, code = m.after_call()
            n_rec = int(plant._I[L.I_NREC])
            if n_rec and self.on_ticks is not None:
                self.on_ticks(plant.blind(self._rec[:n_rec].copy()))
            if self.on_event is not None:
                for ev in plant.events(int(plant._I[L.I_NEV]), apex):
                    self.on_event(ev)
            if apex >= 0:
                done_steps += 1
                self._steps_done += 1
                yield StepResult.from_row(plant.R[0])
                if done_steps < n_steps:
                    m.command_next()
                else:                                # as the plant node: no command after the last step
                    self._pending = True
            if terminal:
                yield StepResult.from_row(plant.R[1])
        self.summary = m.summary(self._steps_done)

    def run(self, n_steps: Optional[int] = None) -> List[StepResult]:
        """steps() to the end: the same results, bit for bit; with nothing to record and
        the scenario's own controller (compilable) in one kernel call."""
        m = self._m
        if self.on_event is not None or self.on_ticks is not None or not compilable(m):
            return list(self.steps(n_steps))
        n_steps = self.scenario.n_steps if n_steps is None else n_steps
        if self._pending:                            # continue a run that stopped at an apex
            m.command_next()
            self._pending = False
        out = []
        if n_steps > 0 and not self.plant.done:
            rows, n_rows, steps, status = run_compiled([m], [n_steps])
            self._steps_done += steps[0]
            # as steps(): no command after the last step asked for
            self._pending = status[0] == "completed"
            out = [StepResult.from_row(r) for r in rows[0, :n_rows[0]]]
        self.summary = m.summary(self._steps_done)
        return out
