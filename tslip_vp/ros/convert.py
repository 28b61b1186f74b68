"""Core values <-> tslip_vp_msgs messages.

Every float is copied as it is (no arithmetic), so a State built here and read
back with `state_to_obs` gives the same float64 bits: the lockstep run over DDS
equals the in-process engine only because of that. Stamps are the one derived
value (simulation time in ns) and carry no physics: time in the physics is the
`time` field / tick * period.
"""
from __future__ import annotations

import math

import numpy as np

from tslip_vp_msgs.msg import ContactEvent, HipTorqueCommand, State, StepSummary, TouchdownCommand

from ..core import layout as L
from ..core.apex import ApexInfo, Command
from ..core.engine import Event
from ..core.metrics import FIELDS, StepResult

FRAME_ID = "world"

# State field <- observation index, in message order (tick/step/phase handled apart)
STATE_FLOATS = [
    ("x", L.O_X), ("y", L.O_Y), ("x_dot", L.O_XD), ("y_dot", L.O_YD),
    ("theta", L.O_TH), ("theta_dot", L.O_THD),
    ("foot_x", L.O_FX), ("foot_y", L.O_FY), ("leg_length", L.O_L), ("leg_length_dot", L.O_LD),
    ("leg_angle", L.O_LA), ("leg_force", L.O_FAX), ("grf_x", L.O_GX), ("grf_y", L.O_GY),
    ("hip_torque", L.O_TAU), ("ground_height", L.O_GROUND), ("time", L.O_T),
]
# StepSummary float fields (all StepResult fields but the three integers/bools)
SUMMARY_INTS = ("step", "valid", "takeoff_reason")
SUMMARY_FLOATS = [f for f in FIELDS if f not in SUMMARY_INTS]


def tick_time(tick: int, rate: float) -> tuple:
    """(sec, nanosec) of tick k: simulation time k / rate, in integer nanoseconds."""
    return divmod(int(round(tick * 1e9 / rate)), 1_000_000_000)


def tick_stamp(stamp, tick: int, rate: float):
    """Header stamp for tick k (tick_time)."""
    stamp.sec, stamp.nanosec = tick_time(tick, rate)
    return stamp


def time_stamp(stamp, t: float):
    ns = int(round(t * 1e9))
    stamp.sec, stamp.nanosec = ns // 1_000_000_000, ns % 1_000_000_000
    return stamp


def stamp_seconds(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


# -- State ------------------------------------------------------------------
def fill_state(msg: State, obs, tick: int, rate: float) -> State:
    """Fill msg (reused between ticks) from an observation array (layout.O_*)."""
    v = obs.tolist() if isinstance(obs, np.ndarray) else list(obs)
    tick_stamp(msg.header.stamp, tick, rate)
    msg.header.frame_id = FRAME_ID
    msg.tick = int(tick)
    msg.step = int(v[L.O_STEP])
    msg.phase = int(v[L.O_PHASE])
    for name, i in STATE_FLOATS:
        setattr(msg, name, v[i])
    return msg


def obs_to_state(obs, tick: int, rate: float) -> State:
    return fill_state(State(), obs, tick, rate)


def state_to_obs(msg: State) -> np.ndarray:
    """The observation array a State carries (bit-exact inverse of fill_state)."""
    obs = np.empty(L.N_O)
    obs[L.O_STEP] = msg.step
    obs[L.O_PHASE] = msg.phase
    for name, i in STATE_FLOATS:
        obs[i] = getattr(msg, name)
    return obs


def state_floats(msg: State) -> tuple:
    """Every physics value of a State (stamps excluded), for bit comparisons."""
    return (msg.tick, msg.step, msg.phase) + tuple(getattr(msg, n) for n, _ in STATE_FLOATS)


# -- ContactEvent -------------------------------------------------------------
def event_to_contact(ev: Event, rate: float, run_id: int = 0) -> ContactEvent:
    """A core Event -> ContactEvent (the apex fields from Event.apex at an APEX)."""
    m = ContactEvent()
    m.run_id = m.state.run_id = run_id
    tick_stamp(m.header.stamp, ev.tick, rate)
    m.header.frame_id = FRAME_ID
    m.type = int(ev.type)
    m.reason = int(ev.reason)
    m.step = int(ev.obs[L.O_STEP])
    m.tick = int(ev.tick)
    m.time = float(ev.obs[L.O_T])
    fill_state(m.state, ev.obs, ev.tick, rate)
    time_stamp(m.state.header.stamp, m.time)
    if ev.apex is not None:
        m.mean_theta_step = float(ev.apex.mean_theta_step)
        m.mean_theta_stance = float(ev.apex.mean_theta_stance)
        m.theta_dot_takeoff = float(ev.apex.theta_dot_takeoff)
    return m


def contact_to_apex(m: ContactEvent) -> ApexInfo:
    """The ApexInfo of an APEX ContactEvent (what Controller.on_apex needs)."""
    if m.type != ContactEvent.APEX:
        raise ValueError(f"contact event of type {m.type} is not an APEX")
    s = m.state
    return ApexInfo(step=int(m.step), y=s.y, x_dot=s.x_dot, theta=s.theta, theta_dot=s.theta_dot,
                    ground=s.ground_height, mean_theta_step=m.mean_theta_step,
                    mean_theta_stance=m.mean_theta_stance, theta_dot_takeoff=m.theta_dot_takeoff)


def contact_floats(m: ContactEvent) -> tuple:
    return ((m.type, m.reason, m.step, m.tick, m.time) + state_floats(m.state)
            + (m.mean_theta_step, m.mean_theta_stance, m.theta_dot_takeoff))


# -- commands -----------------------------------------------------------------
def command_to_touchdown(c: Command, tick: int, stamp=None, run_id: int = 0,
                         controller_id: int = 0) -> TouchdownCommand:
    if c.leg_damping is None:
        raise ValueError("a touch-down command without a leg damping cannot be sent "
                         "(TouchdownCommand.leg_damping is the stance's damping)")
    m = TouchdownCommand()
    if stamp is not None:
        m.header.stamp = stamp
    m.run_id, m.controller_id = run_id, controller_id
    m.leg_damping = float(c.leg_damping)
    m.step = int(c.step)
    m.tick = int(tick)
    m.theta_td = float(c.theta_td)
    m.r_vp = float(c.r_vp)
    m.theta_vp = float(c.theta_vp)
    m.vp_frame = int(c.vp_frame)
    return m


def touchdown_to_command(m: TouchdownCommand) -> Command:
    return Command(step=int(m.step), theta_td=m.theta_td, r_vp=m.r_vp, theta_vp=m.theta_vp,
                   vp_frame=int(m.vp_frame), leg_damping=m.leg_damping)


def hip_torque_msg(tick: int, torque: float, stamp=None, run_id: int = 0,
                   controller_id: int = 0) -> HipTorqueCommand:
    m = HipTorqueCommand()
    if stamp is not None:
        m.header.stamp = stamp
    m.run_id, m.controller_id = run_id, controller_id
    m.tick = int(tick)
    m.torque = float(torque)
    return m


# -- StepSummary ----------------------------------------------------------------
def result_to_summary(r: StepResult, stamp=None, run_id: int = 0) -> StepSummary:
    m = StepSummary()
    if stamp is not None:
        m.header.stamp = stamp
    m.run_id = run_id
    m.step = int(r.step)
    m.valid = bool(r.valid)
    m.takeoff_reason = int(r.takeoff_reason)
    for f in SUMMARY_FLOATS:
        setattr(m, f, float(getattr(r, f)))
    return m


def summary_to_result(m: StepSummary) -> StepResult:
    kw = {f: getattr(m, f) for f in SUMMARY_FLOATS}
    return StepResult(step=int(m.step), valid=bool(m.valid), takeoff_reason=int(m.takeoff_reason),
                      **kw)


def result_floats(r: StepResult) -> tuple:
    """Every value of a StepResult, NaN made comparable (NaN == NaN here)."""
    return tuple(_nan_token(getattr(r, f)) for f in FIELDS)


def _nan_token(v):
    if isinstance(v, float) and math.isnan(v):
        return "nan"
    return v


def bits(values) -> tuple:
    """Floats as their IEEE-754 bit patterns (so -0.0 != 0.0 and NaNs compare)."""
    out = []
    for v in values:
        if isinstance(v, float):
            out.append(np.float64(v).view(np.uint64).item())
        else:
            out.append(v)
    return tuple(out)

