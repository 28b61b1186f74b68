"""The per-tick messages as CDR bytes: core values <-> bytes, the fast twin of convert.py.

The plant and controller publish and take State, Clock, HipTorqueCommand and
TouchdownCommand as serialized CDR (tslip_vp.ros.cdr) instead of message objects.
Each encoder gives exactly the bytes the object path (convert.py, then rclpy's
serialization) gives, padding aside, and each decoder the same values, float bits
included (test/test_ros_wire.py). A field these classes do not know (a later
contract revision) keeps the default of a fresh message object, as in convert.py.
"""
from __future__ import annotations

import collections
import operator
from typing import Dict, NamedTuple, Tuple

import numpy as np

from ..core import layout as L
from ..core.apex import Command
from . import cdr
from .convert import FRAME_ID, STATE_FLOATS, tick_time


class Hip(NamedTuple):
    """A decoded HipTorqueCommand (the message's own field names)."""
    run_id: int
    controller_id: int
    tick: int
    torque: float


class Touchdown(NamedTuple):
    """A decoded TouchdownCommand (the message's own field names: convert.touchdown_to_command
    takes it as it takes the message)."""
    run_id: int
    controller_id: int
    step: int
    tick: int
    theta_td: float
    r_vp: float
    theta_vp: float
    vp_frame: int
    leg_damping: float


class ContactState:
    """A decoded ContactEvent's state, with the message's own field names (convert's
    contact_to_apex and state_to_obs take it as they take the message).

    Not a namedtuple: its 20 fields made every decode free two 20-item tuples, which
    CPython 3.11 and 3.12 put on a free list they never take from, up to 2000 of them
    (python/cpython#121439, fixed in 3.13): 0.4 MB more in the controller over its first
    ~1300 contact events (100k ticks), 4-5 bytes per tick (sys._debugmallocstats)."""
    __slots__ = ("tick", "step", "phase") + tuple(n for n, _ in STATE_FLOATS)

    def __repr__(self):
        return "ContactState(" + ", ".join(f"{n}={getattr(self, n)!r}"
                                           for n in self.__slots__) + ")"


# a decoded ContactEvent, with the message's own field names; `state` a ContactState
Contact = collections.namedtuple("Contact", ("run_id", "type", "reason", "step", "tick", "time",
                                             "mean_theta_step", "mean_theta_stance",
                                             "theta_dot_takeoff", "state"))


class _Layout:
    """A codec, a value template with every leaf's default, and named leaf positions."""

    def __init__(self, type_name: str, names: Tuple[str, ...]):
        self.codec = c = cdr.codec(type_name)
        self.template = list(c.from_msg(c.msg_class()))
        self.pack, self.unpack = c.pack, c.unpack
        self.i: Dict[str, int] = {n: c.index(n) for n in names}


class StateWire:
    """State k from an observation array (layout.O_*), and back."""

    def __init__(self, run_id: int = 0, rate: float = 1000.0):
        self.rate = rate
        lay = self._lay = _Layout("tslip_vp_msgs/msg/State", (
            "header.stamp.sec", "header.stamp.nanosec", "header.frame_id", "run_id", "tick",
            "step", "phase") + tuple(n for n, _ in STATE_FLOATS))
        self._v = lay.template
        self._v[lay.i["header.frame_id"]] = FRAME_ID
        i = lay.i
        self._i_sec, self._i_nsec, self._i_tick = (i["header.stamp.sec"],
                                                   i["header.stamp.nanosec"], i["tick"])
        self._i_step, self._i_phase, self._i_run = i["step"], i["phase"], i["run_id"]
        leaves = [i[n] for n, _ in STATE_FLOATS]
        self._obs_idx = [o for _, o in STATE_FLOATS]
        self._get = operator.itemgetter(*self._obs_idx)
        # the float fields are one run of leaves in State.msg: one slice; else one by one
        run = leaves == list(range(leaves[0], leaves[0] + len(leaves)))
        self._slice = slice(leaves[0], leaves[-1] + 1) if run else None
        self._leaves = leaves
        self._obs_idx_arr = np.array(self._obs_idx)
        # decode: the leaf of each observation index, in index order (one array from them)
        of = {o: leaf for leaf, o in zip(leaves, self._obs_idx)}
        of[L.O_STEP], of[L.O_PHASE] = self._i_step, self._i_phase
        self._obs_leaves = (operator.itemgetter(*(of[o] for o in range(L.N_O)))
                            if sorted(of) == list(range(L.N_O)) else None)
        # the per-tick path: the frame_id is fixed, so is the layout (cdr.Fixed)
        fx = self._fx = lay.codec.fixed(self._v)
        self._a, self._pack = fx.args(), fx.struct.pack
        p = fx.pos
        self._p_sec, self._p_nsec, self._p_tick = p[self._i_sec], p[self._i_nsec], p[self._i_tick]
        self._p_step, self._p_phase, self._p_run = p[self._i_step], p[self._i_phase], p[self._i_run]
        fleaves = [p[leaf] for leaf in leaves]
        self._p_floats = (slice(fleaves[0], fleaves[-1] + 1)
                          if fleaves == list(range(fleaves[0], fleaves[0] + len(fleaves))) else None)
        self._p_fleaves = fleaves
        ofp = {o: p[leaf] for o, leaf in of.items()}
        self._obs_args = (operator.itemgetter(*(ofp[o] for o in range(L.N_O)))
                          if self._obs_leaves is not None else None)
        self.run_id = run_id

    @property
    def run_id(self) -> int:
        return self._v[self._i_run]

    @run_id.setter
    def run_id(self, value: int):
        self._v[self._i_run] = self._a[self._p_run] = value

    def encode(self, obs, tick: int, stamp: tuple = None) -> bytes:
        """State `tick` of an observation (array or list); stamp: tick_time(tick, rate) if
        the caller has it already."""
        a = self._a
        o = obs.tolist() if isinstance(obs, np.ndarray) else obs
        a[self._p_sec], a[self._p_nsec] = stamp or tick_time(tick, self.rate)
        a[self._p_tick] = tick
        a[self._p_step] = int(o[L.O_STEP])
        a[self._p_phase] = int(o[L.O_PHASE])
        if self._p_floats is not None:
            a[self._p_floats] = self._get(o)
        else:
            for p, value in zip(self._p_fleaves, self._get(o)):
                a[p] = value
        return self._pack(*a)

    def decode(self, data: bytes):
        """(run_id, tick, (sec, nanosec), obs) of a State's bytes."""
        t = self._fx.unpack(data) if self._obs_args is not None else None
        if t is not None:           # the plant's own frame_id: the fixed layout
            return (t[self._p_run], t[self._p_tick], (t[self._p_sec], t[self._p_nsec]),
                    np.array(self._obs_args(t), dtype=float))
        v = self._lay.unpack(data)
        if self._obs_leaves is not None:      # every observation entry is a State field
            return (v[self._i_run], v[self._i_tick], (v[self._i_sec], v[self._i_nsec]),
                    np.array(self._obs_leaves(v), dtype=float))
        obs = np.empty(L.N_O)
        if self._slice is not None:
            obs[self._obs_idx_arr] = v[self._slice]
        else:
            obs[self._obs_idx_arr] = [v[leaf] for leaf in self._leaves]
        obs[L.O_STEP] = v[self._i_step]
        obs[L.O_PHASE] = v[self._i_phase]
        return v[self._i_run], v[self._i_tick], (v[self._i_sec], v[self._i_nsec]), obs


class ClockWire:
    """rosgraph_msgs/Clock of tick k."""

    def __init__(self, rate: float = 1000.0):
        self.rate = rate
        lay = _Layout("rosgraph_msgs/msg/Clock", ("clock.sec", "clock.nanosec"))
        if lay.i != {"clock.sec": 0, "clock.nanosec": 1} or len(lay.template) != 2:
            raise cdr.CodecError("rosgraph_msgs/msg/Clock is not (clock.sec, clock.nanosec)")
        self._pack = lay.codec.fixed(lay.template).struct.pack

    def encode(self, tick: int, stamp: tuple = None) -> bytes:
        """stamp: tick_time(tick, rate) if the caller has it already."""
        sec, nsec = stamp or tick_time(tick, self.rate)
        return self._pack(cdr.ENCAPSULATION, sec, nsec)


class HipWire:
    """HipTorqueCommand: (tick, stamp, torque) -> bytes -> Hip."""

    def __init__(self, run_id: int = 0, controller_id: int = 0):
        lay = self._lay = _Layout("tslip_vp_msgs/msg/HipTorqueCommand", (
            "header.stamp.sec", "header.stamp.nanosec", "run_id", "controller_id", "tick",
            "torque"))
        i = lay.i
        self._v = lay.template
        self._i_sec, self._i_nsec = i["header.stamp.sec"], i["header.stamp.nanosec"]
        self._i_run, self._i_ctrl, self._i_tick, self._i_tau = (i["run_id"], i["controller_id"],
                                                                i["tick"], i["torque"])
        # the per-tick path: the layout of an empty frame_id (what HipWire sends; cdr.Fixed)
        fx = self._fx = lay.codec.fixed(self._v)
        self._a, self._pack, p = fx.args(), fx.struct.pack, fx.pos
        self._p_sec, self._p_nsec, self._p_tick, self._p_tau = (
            p[self._i_sec], p[self._i_nsec], p[self._i_tick], p[self._i_tau])
        self._p_run, self._p_ctrl = p[self._i_run], p[self._i_ctrl]
        self._fields = operator.itemgetter(self._p_run, self._p_ctrl, self._p_tick, self._p_tau)
        self.set_ids(run_id, controller_id)

    def set_ids(self, run_id: int, controller_id: int):
        self._v[self._i_run], self._v[self._i_ctrl] = run_id, controller_id
        self._a[self._p_run], self._a[self._p_ctrl] = run_id, controller_id

    def encode(self, tick: int, stamp: tuple, torque: float) -> bytes:
        a = self._a
        a[self._p_sec], a[self._p_nsec] = stamp
        a[self._p_tick] = tick
        a[self._p_tau] = torque
        return self._pack(*a)

    def decode(self, data: bytes) -> Hip:
        return Hip._make(self.fields(data))

    def fields(self, data: bytes) -> tuple:
        """(run_id, controller_id, tick, torque) of a HipTorqueCommand's bytes."""
        t = self._fx.unpack(data)
        if t is not None:
            return self._fields(t)
        v = self._lay.unpack(data)
        return v[self._i_run], v[self._i_ctrl], v[self._i_tick], v[self._i_tau]


class TouchdownWire:
    """TouchdownCommand: (Command, tick, stamp) -> bytes -> Touchdown; the command's
    leg_damping is the message's."""

    def __init__(self, run_id: int = 0, controller_id: int = 0):
        lay = self._lay = _Layout("tslip_vp_msgs/msg/TouchdownCommand",
                                  ("header.stamp.sec", "header.stamp.nanosec") + Touchdown._fields)
        self._v = lay.template
        self._i = lay.i
        self._get = operator.itemgetter(*(lay.i[f] for f in Touchdown._fields))
        self.set_ids(run_id, controller_id)

    def set_ids(self, run_id: int, controller_id: int):
        self._v[self._i["run_id"]], self._v[self._i["controller_id"]] = run_id, controller_id

    def encode(self, c: Command, tick: int, stamp: tuple) -> bytes:
        if c.leg_damping is None:
            raise ValueError("a touch-down command without a leg damping cannot be sent")
        v, i = self._v, self._i
        v[i["header.stamp.sec"]], v[i["header.stamp.nanosec"]] = stamp
        v[i["tick"]], v[i["leg_damping"]] = tick, float(c.leg_damping)
        v[i["step"]], v[i["vp_frame"]] = int(c.step), int(c.vp_frame)
        v[i["theta_td"]], v[i["r_vp"]], v[i["theta_vp"]] = (float(c.theta_td), float(c.r_vp),
                                                            float(c.theta_vp))
        return self._lay.pack(v)

    def decode(self, data: bytes) -> Touchdown:
        return Touchdown(*self._get(self._lay.unpack(data)))


class ContactWire:
    """ContactEvent of a core Event (the message convert.event_to_contact makes) as bytes.

    Not a per-tick message, but on the realtime path: the contact events of tick k are
    published before State k, and as message objects they cost ~0.4 ms of a 1 ms period
    (measured in the plant at 1 kHz; bytes: ~0.05 ms)."""

    _STATE = ("header.stamp.sec", "header.stamp.nanosec", "header.frame_id", "run_id", "tick",
              "step", "phase") + tuple(n for n, _ in STATE_FLOATS)
    _APEX = ("mean_theta_step", "mean_theta_stance", "theta_dot_takeoff")

    def __init__(self, run_id: int = 0, rate: float = 1000.0):
        self.rate = rate
        lay = self._lay = _Layout("tslip_vp_msgs/msg/ContactEvent", (
            "header.stamp.sec", "header.stamp.nanosec", "header.frame_id", "run_id", "type",
            "reason", "step", "tick", "time") + self._APEX
            + tuple("state." + n for n in self._STATE))
        self._v, i = lay.template, lay.i
        self._i = i
        self._v[i["header.frame_id"]] = self._v[i["state.header.frame_id"]] = FRAME_ID
        self._v[i["run_id"]] = self._v[i["state.run_id"]] = run_id
        self._floats = [(i["state." + n], o) for n, o in STATE_FLOATS]
        self._apex = [i[n] for n in self._APEX]
        self._apex_default = [self._v[j] for j in self._apex]
        self._get_contact = operator.itemgetter(*(i[n] for n in Contact._fields[:-1]))
        # (slot setter, leaf position) of each ContactState field: set one by one, no tuple
        self._set_state = [(getattr(ContactState, n).__set__, i["state." + n])
                           for n in ContactState.__slots__]

    def encode(self, ev) -> bytes:
        v, i = self._v, self._i
        o = ev.obs.tolist() if isinstance(ev.obs, np.ndarray) else list(ev.obs)
        tick, step, t = int(ev.tick), int(o[L.O_STEP]), float(o[L.O_T])
        v[i["header.stamp.sec"]], v[i["header.stamp.nanosec"]] = tick_time(tick, self.rate)
        v[i["type"]], v[i["reason"]] = int(ev.type), int(ev.reason)
        v[i["step"]] = v[i["state.step"]] = step
        v[i["tick"]] = v[i["state.tick"]] = tick
        v[i["time"]] = t
        v[i["state.phase"]] = int(o[L.O_PHASE])
        for leaf, j in self._floats:
            v[leaf] = o[j]
        # the state's stamp is the event's exact time (convert.time_stamp)
        v[i["state.header.stamp.sec"]], v[i["state.header.stamp.nanosec"]] = \
            divmod(int(round(t * 1e9)), 1_000_000_000)
        a = ev.apex
        values = (self._apex_default if a is None else
                  (float(a.mean_theta_step), float(a.mean_theta_stance),
                   float(a.theta_dot_takeoff)))
        for leaf, x in zip(self._apex, values):
            v[leaf] = x
        return self._lay.pack(v)

    def decode(self, data: bytes) -> Contact:
        """The fields a controller uses (Contact, ContactState) of a ContactEvent's bytes:
        ~0.2 ms less than rclpy's message object on a realtime controller's path."""
        v = self._lay.unpack(data)
        state = object.__new__(ContactState)
        for put, j in self._set_state:
            put(state, v[j])
        return Contact(*self._get_contact(v), state)


class SummaryWire:
    """StepSummary of a core StepResult at tick k (convert.result_to_summary's message)."""

    def __init__(self, run_id: int = 0, rate: float = 1000.0):
        from .convert import SUMMARY_FLOATS, SUMMARY_INTS
        self.rate = rate
        lay = self._lay = _Layout("tslip_vp_msgs/msg/StepSummary", (
            "header.stamp.sec", "header.stamp.nanosec", "run_id") + SUMMARY_INTS
            + tuple(SUMMARY_FLOATS))
        self._v, i = lay.template, lay.i
        self._i = i
        self._v[i["run_id"]] = run_id
        self._floats = [(i[f], f) for f in SUMMARY_FLOATS]

    def encode(self, r, tick: int) -> bytes:
        v, i = self._v, self._i
        v[i["header.stamp.sec"]], v[i["header.stamp.nanosec"]] = tick_time(tick, self.rate)
        v[i["step"]], v[i["valid"]] = int(r.step), bool(r.valid)
        v[i["takeoff_reason"]] = int(r.takeoff_reason)
        for leaf, f in self._floats:
            v[leaf] = float(getattr(r, f))
        return self._lay.pack(v)
