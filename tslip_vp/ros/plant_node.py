"""The plant node (`ros2 run tslip_vp plant`): the TSLIP plant over DDS.

Wraps tslip_vp.core.engine.Plant, built without a command: at tick 0 it
awaits the controller's touch-down command for step 0. Per tick k it publishes
the contact events of tick k, their step summaries, /clock and the state k,
then integrates k -> k+1 once the commands due for tick k are there (lockstep)
or when the wall clock says so (realtime: the rules of tslip_vp.ros.realtime). The
protocol is written down in msg_defs/tslip_vp_msgs/CONTRACT.md.

The per-tick traffic is CDR bytes (tslip_vp.ros.wire): State and Clock are published
as bytes, the commands taken raw and decoded by the generated codec; every other node
sees ordinary messages. One wait set takes everything ready at once
(takeloop.TakeLoop); services and parameters are served between waits.

Parameters: the `/**` (model.*) and `plant` (n_steps, sim.*, terrain.*,
initial.*) sections of a scenario file, plus transport.*:

  transport.mode               lockstep (default) | realtime
  transport.command_timeout    [s] lockstep: end with an error after waiting this long for a
                               valid command; realtime: log that the controller is silent
                               (the hold rule has already gone to zero torque) (default 5.0)
  transport.hold_timeout       [s] realtime: a missing hip torque is replaced by the newest
                               valid one while that is at most this old (simulation time),
                               by zero torque after that (default 0.005: 5 ticks at 1 kHz)
  transport.wait_log           [s] lockstep: log (and publish a WAITING status) after waiting
                               this long for a command (default 1.0)
  transport.discovery_timeout  [s] give up if the controller is not discovered (default 30.0)
  transport.wait_for           topics of this node that must have subscribers before tick 0,
                               "name" or "name:count" (default ["state", "contact"])
  transport.run_id             this run's identity in every message (CONTRACT.md, "Run identity");
                               0 (default): a random one
  transport.max_ahead          [ticks] a command for a tick beyond the plant's tick + this is
                               refused (TOO_FAR_AHEAD): the buffer of future commands is bounded
                               (default 100)
  transport.history_depth      samples the stream writers (state, contact, clock, refusals) keep
                               for a reader that is behind (KEEP_LAST; default 5000)
  transport.expect_recorder    lockstep: keep within transport.recorder_window ticks of the
                               run's recorder's progress (recorder_progress; bringup --record
                               sets it; default false). Realtime never waits for it.
  transport.recorder_window    [ticks] how far State may run ahead of it (default 1000)
  transport.recorder_timeout   [s] no progress this long: the recorder is lost, said in the log
                               and in a status, and the run goes on unrecorded (default 2.0)
  transport.dds_filters        true: other runs' and identity-less commands are also kept off
                               the command readers inside DDS (content filters, set when the
                               readers are created and never changed), at a CPU cost per tick
                               on both sides (default false: refused by the plant's own checks)
  transport.cpu_latency_us     [us] realtime: a PM QoS CPU latency request held for the run
                               (/dev/cpu_dma_latency, needs root; refused: logged, the run goes
                               on; the summary line says which); < 0: none (default 0)

Run identity (CONTRACT.md): the plant binds to the controller whose valid touch-down
command for tick 0 of this run arrives first; every other command (another run_id or
controller_id) is a stranger's: refused, counted, published and logged rate-limited.
One plant per namespace: a plant that sees another one running there (or starting, and
winning the tie-break) ends at once (exit 2).

Exit status: 0 completed, 1 fall or damping limit, 2 error (invalid parameter,
command timeout, discovery timeout, controller lost, another plant in the namespace,
interrupted).
"""
from __future__ import annotations

import gc
import sys
import time
from typing import Dict, List, Optional

import rclpy
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from tslip_vp_msgs.msg import (CommandRefusal, ContactEvent, EpisodeStatus, HipTorqueCommand, State,
                               StepSummary, TouchdownCommand)

from ..config import scenario_from_sections, unflatten
from ..core import layout as L
from ..core.apex import Command
from ..core.engine import CommandRefused, Event, Plant, Scenario
from ..core.params import ParameterError
from ..parameters import PLANT_TRANSPORT
from . import topics as T
from . import cdr
from .realtime import CpuLatency, Pacer, RealtimeRules, SlackGC, TickTrace, realtime_text
from .takeloop import RecorderGate, TakeLoop, bytes_publisher, publish_waiting, wait_all_acked
from .common import (RCLPY_PARAMETERS, StopFlag, check_cpu, check_cpu_latency, check_flag,
                     check_run_id, check_seconds, graph_view, pin_to_cpu, writer_gids,
                     check_sections_apply, declare_all,
                     describe_error, exit_now, init_rclpy, param_values, plant_defaults,
                     shared_defaults, shutdown_rclpy, start_error)
from .convert import tick_stamp, tick_time, touchdown_to_command
from .wire import ClockWire, ContactWire, HipWire, StateWire, SummaryWire, TouchdownWire
from .filters import (IDENTITY, NOT_IDENTITY, U64_MAX, HiddenSubscription, set_filter,
                      subscribe_filtered)

# transport.* defaults and every description: tslip_vp/parameters.py
TRANSPORT_DEFAULTS = PLANT_TRANSPORT
FINAL_CAUSES = {"completed": EpisodeStatus.CAUSE_COMPLETED, "fall": EpisodeStatus.CAUSE_FALL,
                "damping_limit": EpisodeStatus.CAUSE_DAMPING_LIMIT}
SIGNAL_CAUSES = {"SIGINT": EpisodeStatus.CAUSE_SIGINT, "SIGTERM": EpisodeStatus.CAUSE_SIGTERM}
# refusals: published at most REFUSAL_RATE per second after a burst (CommandRefusal.suppressed
# counts the rest), logged at most LOG_RATE per second; every one is counted in EpisodeStatus
REFUSAL_RATE, REFUSAL_BURST = 10.0, 20
LOG_RATE, LOG_BURST = 1.0, 5
UNBOUND = -1              # controller_id before one is bound: no message carries it (uint64)
RIVALS_MAX = 64           # other plants' statuses remembered
PENDING_MAX = 16          # before a controller is bound: hip torques of this run kept for at
PENDING_PER = 8           # most this many controller_ids, this many per controller_id
PEER_CHECK = 0.25         # [s] a silent controller: look in the graph this often whether it left
FLUSH_TIMEOUT = 1.0       # [s] at the end: wait at most this long for acknowledgements, in all
SETTLE_TIMEOUT = 0.5      # [s] before tick 0: wait at most this long to hear from another plant
                          # whose status writer is matched but whose status has not arrived
STATUS_SLACK = 0.5e-3     # [s] realtime: a step's status goes out only with this much of the
                          # period left (its write costs ~0.3-0.4 ms: FIGURES.md, rt4/rt5) ...
STATUS_DEFER = 50         # [ticks] ... and waits at most this long for a slack that has it
STRANGER_FLOOD = 1000     # refused strangers' commands during a command timeout: a flood
PER_SUB = 64              # messages taken from one subscription before the next one's turn
CHECK_PERIOD = 0.01       # [s] lockstep: waits (logs, timeouts) checked this often
AUDIT_PERIOD = 0.05       # [s] the strangers' commands are taken this often,
AUDIT_MAX = 1000          # at most this many per topic each time (a faster flood is throttled
                          # by the reliable protocol: its writer waits for this plant)
# the realtime trace's tables (TickTrace): per tick integrated (monotonic times: its deadline,
# the wake-up, the commands taken, the next state out, the slack's collector; flags), per hip
# torque taken (DDS's reception time, the take) and per status written (its write)
PLANT_TRACE = {"tick": ("tick", "deadline", "wake", "taken", "sent", "missing", "apex", "gc"),
               "hip": ("tick", "received", "taken"),
               "status": ("tick", "start", "end")}
# may change while an episode runs; everything else is fixed for the episode
RUNTIME_PARAMETERS = {"transport.command_timeout", "transport.wait_log", "transport.hold_timeout"}


def check_transport(t: Dict[str, object]) -> None:
    """Validate the transport.* values (ParameterError names the parameter)."""
    if t["transport.mode"] not in ("lockstep", "realtime"):
        raise ParameterError(f"parameter 'transport.mode' = {t['transport.mode']!r} "
                             "is not one of ['lockstep', 'realtime']")
    check_seconds(t, ("transport.command_timeout", "transport.wait_log",
                      "transport.discovery_timeout", "transport.hold_timeout",
                      "transport.recorder_timeout"))
    parse_wait_for(t["transport.wait_for"])
    depth, window = t["transport.history_depth"], t["transport.recorder_window"]
    for n, v in (("transport.history_depth", depth), ("transport.recorder_window", window)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ParameterError(f"parameter '{n}' = {v!r} must be an integer >= 1")
    if window * 2 > depth:   # the unacknowledged samples of a recorder that keeps up
        raise ParameterError(f"parameter 'transport.recorder_window' = {window} must be at most "
                             f"half of transport.history_depth = {depth}")
    check_flag(t, "transport.expect_recorder")
    check_run_id(t, "a random one")
    check_flag(t, "transport.dds_filters")
    check_cpu_latency(t)
    check_cpu(t)
    ma = t["transport.max_ahead"]
    if isinstance(ma, bool) or not isinstance(ma, int) or ma < 0:
        raise ParameterError(f"parameter 'transport.max_ahead' = {ma!r} must be an integer >= 0 "
                             "(ticks)")


class TokenBucket:
    """At most `burst` at once, then `rate` per second."""

    def __init__(self, rate: float, burst: int):
        self.rate, self.burst = rate, burst
        self.tokens, self.t = float(burst), time.monotonic()

    def available(self) -> bool:
        now = time.monotonic()
        self.tokens = min(self.burst, self.tokens + (now - self.t) * self.rate)
        self.t = now
        return self.tokens >= 1.0

    def take(self) -> bool:
        if self.available():
            self.tokens -= 1.0
            return True
        return False


def _check_sampled(sc: Scenario):
    if sc.sim.mode != "sampled":
        raise ParameterError(f"parameter 'sim.mode' = {sc.sim.mode!r}: the plant node runs "
                             "'sampled' only (the continuous mode is in-process: ./tslip-vp simulate)")


def parse_wait_for(items) -> List[tuple]:
    out = []
    own = {T.STATE, T.CONTACT, T.STEP_SUMMARY, T.EPISODE_STATUS, T.COMMAND_REFUSALS, T.CLOCK}
    for item in list(items or []):
        name, _, count = str(item).partition(":")
        try:
            n = int(count) if count else 1
        except ValueError:
            n = -1
        if name not in own or n < 1:
            raise ParameterError(f"parameter 'transport.wait_for' entry {item!r} must be 'topic' or "
                                 f"'topic:count' with a topic of the plant {sorted(own)} and count >= 1")
        out.append((name, n))
    return out


class PlantNode(Node):
    def __init__(self):
        super().__init__("plant")
        self._shared, self._plant = shared_defaults(), plant_defaults()
        declare_all(self, "plant", (self._shared, self._plant, TRANSPORT_DEFAULTS),
                    RCLPY_PARAMETERS)
        self.scenario = self._build_scenario()
        _check_sampled(self.scenario)
        self.transport = self._transport()
        check_transport(self.transport)
        self.mode = self.transport["transport.mode"]
        self.rate = self.scenario.sim.control_rate
        self.cpu_latency: Optional[CpuLatency] = None     # realtime: held for the run
        # realtime: a per-tick record for diagnosis (TSLIP_VP_RT_TRACE; bench_realtime --trace)
        self.trace = TickTrace.from_env("plant", PLANT_TRACE) \
            if self.transport["transport.mode"] == "realtime" else None
        pin_to_cpu(self.transport["transport.cpu"], self.get_logger())

        stream = T.stream_qos(self.transport["transport.history_depth"])
        self.pub_clock = self.create_publisher(Clock, T.CLOCK, stream)
        self.pub_state = self.create_publisher(State, T.STATE, stream)
        self.pub_contact = self.create_publisher(ContactEvent, T.CONTACT, stream)
        self.pub_summary = self.create_publisher(StepSummary, T.STEP_SUMMARY, T.SUMMARY_QOS)
        self.pub_status = self.create_publisher(EpisodeStatus, T.EPISODE_STATUS, T.STATUS_QOS)
        self.pub_refusal = self.create_publisher(CommandRefusal, T.COMMAND_REFUSALS, stream)
        self._put_clock, self._put_state = bytes_publisher(self.pub_clock), \
            bytes_publisher(self.pub_state)
        self.loop = TakeLoop(self, per_sub=PER_SUB)
        # the run's identity is checked here, on every command (two integer compares after
        # the decode). With transport.dds_filters also inside DDS (filters.py): these readers
        # then pass only the run's commands (of any controller: the bound one is told apart
        # here), and other runs' and identity-less ones arrive apart, on subscriptions the
        # plant drains at its own pace. Each reader gets its filter when it is created and
        # keeps it: no reader a writer matched is replaced later (its first samples would be
        # lost), and no filter changes while commands flow (Fast DDS 2.14 then crashes the
        # writer evaluating it, or the reader; CONTRACT.md, "Run identity"). Off by default:
        # a filter costs every matched writer a deserialization per sample, about +100 us
        # CPU per tick on each side of the pair (CONTRACT.md, "Performance"); without, a
        # flood of strangers' commands costs this process their takes (PER_SUB keeps it
        # from holding up the other topic).
        self.run_id = self.transport["transport.run_id"] or T.new_id()
        self.controller_id = UNBOUND
        ids = self._filter_ids()
        dds = bool(self.transport["transport.dds_filters"])
        self.sub_hip, hip_filtered = self._subscribe_commands(HipTorqueCommand, T.HIP_TORQUE,
                                                              self._on_hip, dds, ids)
        self.sub_td, td_filtered = self._subscribe_commands(TouchdownCommand, T.TOUCHDOWN,
                                                            self._on_touchdown, dds, ids)
        self.filtered = hip_filtered and td_filtered
        self.recorder_gate = None
        if self.transport["transport.expect_recorder"] and self.mode == "lockstep":
            self.recorder_gate = RecorderGate(
                self.loop, T.RECORDER_PROGRESS, lambda: self.run_id,
                self.transport["transport.recorder_window"],
                self.transport["transport.recorder_timeout"], self._recorder_lost,
                self._recorder_news, self._recorder_wait, self.transport["transport.wait_log"])
        # the codec follows the installed .msg files and must match the type support in use
        cdr.check_endpoints(self, [self.pub_state, self.pub_clock, self.pub_contact,
                                  self.pub_summary, self.sub_hip, self.sub_td])
        self._hip_wire, self._td_wire = HipWire(), TouchdownWire()
        self._hip_fields = self._hip_wire.fields      # (run_id, controller_id, tick, torque)
        self.audit_subs = []
        if self.filtered:
            for msg_type, topic in ((HipTorqueCommand, T.HIP_TORQUE),
                                    (TouchdownCommand, T.TOUCHDOWN)):
                sub = HiddenSubscription(self, msg_type, topic, T.COMMAND_QOS,
                                         NOT_IDENTITY, ids)
                if not sub.filtered:
                    sub.destroy()
                    continue
                self.audit_subs.append(sub)
        self._next_audit = 0.0
        # other plants of this namespace announce themselves on the latched status (taken
        # every 0.1 s, not waited on: its own statuses come back on it, and a rival has no
        # tick to wait for)
        self.sub_status = self.loop.subscribe(EpisodeStatus, T.EPISODE_STATUS,
                                              T.STATUS_QOS, self._on_status, raw=False,
                                              wait=False)
        self.start_time = time.time()
        self.rivals: Dict[tuple, EpisodeStatus] = {}     # (run_id, start_time) -> latest status
        self.conflict: Optional[EpisodeStatus] = None    # the plant this one gives way to
        self._own_pubs = {T.STATE: self.pub_state, T.CONTACT: self.pub_contact,
                          T.STEP_SUMMARY: self.pub_summary, T.EPISODE_STATUS: self.pub_status,
                          T.COMMAND_REFUSALS: self.pub_refusal, T.CLOCK: self.pub_clock}
        self._announce()
        self._warm_up()
        self._new_episode()
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._publish_status("starting", "waiting for the controller")

    # -- parameters ------------------------------------------------------------
    def _sections(self, changes=None):
        shared = unflatten(param_values(self, self._shared, changes))
        plant = unflatten(param_values(self, self._plant, changes))
        return shared, plant

    def _build_scenario(self, changes=None) -> Scenario:
        shared, plant = self._sections(changes)
        try:
            return scenario_from_sections(shared, plant, {})
        except ParameterError as e:
            raise ParameterError(describe_error(e)) from None

    def _transport(self, changes=None) -> Dict[str, object]:
        return param_values(self, TRANSPORT_DEFAULTS, changes)

    def _on_set_parameters(self, params) -> SetParametersResult:
        changes = {p.name: p.value for p in params}
        try:
            if set(changes) - RCLPY_PARAMETERS - set(TRANSPORT_DEFAULTS):
                sc = self._build_scenario(changes)
                _check_sampled(sc)
            else:
                sc = None
            check_transport(self._transport(changes))
        except ParameterError as e:
            self.get_logger().warning(f"parameter change refused: {e}")
            return SetParametersResult(successful=False, reason=str(e))
        fixed = sorted(set(changes) - RUNTIME_PARAMETERS - RCLPY_PARAMETERS)
        if fixed and self.started:
            reason = (f"the episode is running: {', '.join(repr(n) for n in fixed)} "
                      f"{'is' if len(fixed) == 1 else 'are'} fixed for the episode (at run time "
                      f"only {', '.join(sorted(RUNTIME_PARAMETERS))} may change)")
            self.get_logger().warning(f"parameter change refused: {reason}")
            return SetParametersResult(successful=False, reason=reason)
        self.transport = self._transport(changes)
        self.rt.hold_timeout = self.transport["transport.hold_timeout"]
        if not self.started:
            self.mode = self.transport["transport.mode"]
            if sc is not None:
                self.scenario = sc
                self.rate = sc.sim.control_rate
                self._new_episode()
        return SetParametersResult(successful=True)

    # -- episode ------------------------------------------------------------------
    def _announce(self):
        """The first status, before the warm-up and any episode exist (T.WARMING_UP)."""
        m = EpisodeStatus(contract_version=EpisodeStatus.CONTRACT_VERSION, run_id=self.run_id,
                          start_time=self.start_time, code=EpisodeStatus.STARTING,
                          status="starting", reason=T.WARMING_UP, mode=self.mode)
        self.pub_status.publish(m)

    def _warm_up(self):
        """Load the compiled kernel now (a throwaway plant, one tick), not at the first tick."""
        from ..core.engine import Controller
        sc = self.scenario
        p = Plant.from_scenario(sc)
        p.apply_command(Controller(sc.controller, sc.model.d_hip, p.observation(), sc.model.c).command)
        p.tick(0.0)
        p.observation()

    def _new_episode(self):
        sc = self.scenario
        # kept across rebuilds before tick 0 (a parameter change does not make a new run)
        ids_before = self._filter_ids()
        self.run_id = self.transport["transport.run_id"] or self.run_id
        self.plant = Plant.from_scenario(sc)
        self.hip: Dict[int, float] = {}            # tick -> valid torque
        self.td: Dict[int, Command] = {}           # tick -> touch-down command
        self.controller_id = UNBOUND               # the bound controller
        self._td0 = self._hip0 = None              # its answers to State 0 (repeats ignored)
        self._pending_hip: Dict[int, list] = {}    # before binding: controller_id -> [(tick, tau)]
        self._controller_gids = set()              # its hip_torque writers in the graph
        self._next_peer_check = 0.0
        self._pub_bucket = TokenBucket(REFUSAL_RATE, REFUSAL_BURST)
        self._log_bucket = TokenBucket(LOG_RATE, LOG_BURST)
        self._suppressed = self._log_suppressed = 0
        self._foreign_at_wait = 0
        self.final_cause = EpisodeStatus.CAUSE_NONE
        if ids_before != self._filter_ids():
            self._apply_filters()          # a new run_id before tick 0 (a parameter change)
        self.steps_done = 0
        self.started = False
        self.finished = False
        self.final_status, self.final_reason = "", ""
        self.n_received = self.n_refused = self.n_foreign = 0
        self.n_hip_late = self.n_td_late = 0       # lockstep: stale commands
        self.t_start = None
        self._tick_wall = 0.0          # wall time when state k was published
        self._wait_logged = False
        self._hip_wall = 0.0           # realtime: wall time of the last valid hip torque
        self._silent_logged = False
        self.status_due = -1           # realtime: the tick since which a step's status is due
        self._state_wire, self._clock_wire = StateWire(self.run_id, self.rate), ClockWire(self.rate)
        self._contact_wire = ContactWire(self.run_id, self.rate)
        self._summary_wire = SummaryWire(self.run_id, self.rate)
        # realtime: the rules (hold, touch-down during flight, counts, latency) and the clock
        self.rt = RealtimeRules(self.plant, self.rate, self.transport["transport.hold_timeout"])
        self.pacer: Optional[Pacer] = None
        self._lockstep = False         # the lockstep tick's fast path (_on_hip), from tick 0

    def discovery_missing(self) -> List[str]:
        """What is not matched yet: subscribers of the listed topics, the command publishers."""
        missing = []
        for name, n in parse_wait_for(self.transport["transport.wait_for"]):
            if self._own_pubs[name].get_subscription_count() < n:
                missing.append(f"{'a' if n == 1 else n} subscriber{'s' if n > 1 else ''} "
                               f"on '{name}'")
        if self.sub_hip.get_publisher_count() < 1:
            missing.append(f"a publisher on '{T.HIP_TORQUE}'")
        if self.sub_td.get_publisher_count() < 1:
            missing.append(f"a publisher on '{T.TOUCHDOWN}'")
        return missing

    def unheard_plants(self) -> int:
        """Status writers matched on episode_status (besides this plant's) not heard from."""
        return max(0, self.sub_status.get_publisher_count() - 1 - len(self.rivals))

    # -- one plant per namespace ------------------------------------------------------
    def _on_status(self, msg: EpisodeStatus, info=None):
        key = (msg.run_id, msg.start_time)
        if key == (self.run_id, self.start_time):
            return                                     # its own
        if key not in self.rivals and len(self.rivals) >= RIVALS_MAX:
            self.rivals.pop(next(iter(self.rivals)))   # bounded, whatever floods the topic
        self.rivals[key] = msg
        if msg.final:
            return                                     # heard; an ending plant is no rival
        if self.conflict is None and not self.finished and self._gives_way_to(msg):
            self.conflict = msg

    def _gives_way_to(self, other: EpisodeStatus) -> bool:
        """The tie-break between two plants of one namespace (both evaluate it the same way):
        a plant that has started ticking keeps the namespace over one still starting; between
        two alike, the one started first (wall clock), then the lower run_id."""
        other_started = other.code != EpisodeStatus.STARTING
        if other_started != self.started:
            return other_started
        return (other.start_time, other.run_id) < (self.start_time, self.run_id)

    def conflict_reason(self) -> str:
        o = self.conflict
        ns = self.get_namespace()
        age = time.time() - o.start_time
        what = (f"is {o.status} (tick {o.ticks}, step {o.steps})" if o.code != EpisodeStatus.STARTING
                else "is starting")
        return (f"another plant (run_id {o.run_id}, started {age:.1f} s ago) {what} in namespace "
                f"'{ns}': one plant per namespace, this one gives way (run it in another "
                f"namespace, e.g. -r __ns:=/sim2)")

    def start(self):
        """Tick 0: publish the initial state; the controller answers it."""
        self.started = True
        # fixed from here on (_on_set_parameters): the lockstep tick's fast path (_on_hip)
        self._lockstep = self.mode == "lockstep"
        self._tau_max = self.plant.sim.tau_max
        self.t_start = time.monotonic()
        self.cpu_start = time.process_time()
        self._publish_status("running", "")
        self._publish_tick([])

    def _send_state(self, k: int):
        """The Clock and the State of tick k, the last of a tick's messages."""
        stamp = tick_time(k, self.rate)
        self._put_clock(self._clock_wire.encode(k, stamp))
        self._put_state(self._state_wire.encode(self.plant.observation_values(), k, stamp))
        self._tick_wall = time.monotonic()
        self._wait_logged = False
        self._foreign_at_wait = self.n_foreign

    def _publish_tick(self, events: List[Event]):
        p = self.plant
        apex = False
        for ev in events:       # as bytes: objects cost ~0.4 ms of a realtime period
            publish_waiting(self.pub_contact, self._contact_wire.encode(ev))
            if ev.step_result is not None:
                publish_waiting(self.pub_summary,
                                self._summary_wire.encode(ev.step_result, ev.tick))
            if ev.type == L.EV_APEX:
                self.steps_done += 1
                apex = True
        k = p.k
        if self.recorder_gate is not None:
            self.recorder_gate.wait(k)     # the run's recorder stays lossless
        self._send_state(k)
        if self.mode == "realtime":
            self.rt.sent(p.k, time.time())
        if p.done:
            self.finish(p.status, p.reason)
        elif self.steps_done >= self.scenario.n_steps:
            self.finish("completed", "")
        elif apex:                     # the latched status stays current: once per step
            if self.mode == "realtime":
                self.status_due = k        # in the slack of a period (status_in_slack)
            else:
                self._publish_status("running", "")

    def _recorder_lost(self, sentence: str):
        self.get_logger().warning(sentence)
        self._publish_status("running", sentence)

    def _recorder_news(self, sentence: str):
        self.get_logger().info(sentence)
        self._publish_status("running", sentence)

    def _recorder_wait(self, sentence: str):
        self.get_logger().warning(sentence)
        self._publish_status("waiting", sentence)

    # -- commands -------------------------------------------------------------------
    def _refuse(self, command: int, cause: int, tick: int, step: int, reason, controller_id: int):
        """Refuse a command: counted always; published and logged rate-limited (a flood of
        refusals costs a counter increment each). reason: a sentence, or a callable making
        it (only called when the refusal is published or logged)."""
        if cause == CommandRefusal.STRANGER:
            self.n_foreign += 1
        elif cause != CommandRefusal.TOO_LATE:     # too late: counted by the realtime rules
            self.n_refused += 1
        publish = self._pub_bucket.take()
        log = self._log_bucket.take()
        if not (publish or log):
            self._suppressed += 1
            self._log_suppressed += 1
            return
        text = reason() if callable(reason) else reason
        if publish:
            m = CommandRefusal()
            tick_stamp(m.header.stamp, self.plant.k, self.rate)
            m.run_id, m.controller_id = self.run_id, controller_id
            m.command, m.cause, m.tick, m.step, m.plant_tick = command, cause, tick, step, self.plant.k
            m.suppressed, m.reason = self._suppressed, text
            self._suppressed = 0
            try:
                self.pub_refusal.publish(m)
            except Exception:             # a full writer: the refusal is still counted
                pass
        else:
            self._suppressed += 1
        if log:
            more = (f" ({self._log_suppressed} more refusals not logged)"
                    if self._log_suppressed else "")
            self._log_suppressed = 0
            (self.get_logger().warning if cause == CommandRefusal.STRANGER
             else self.get_logger().error)(
                f"refused {'hip torque' if command == 0 else 'touch-down'} command for tick "
                f"{tick}: {text}{more}")
        else:
            self._log_suppressed += 1

    def _stranger_reason(self, run_id: int, controller_id: int):
        def text():
            if run_id != self.run_id:
                return (f"run_id {run_id} is not this plant's run ({self.run_id}): a stranger's "
                        "command")
            if self.controller_id == UNBOUND:
                return (f"controller_id {controller_id}: no controller is bound yet (a controller "
                        "binds with a valid touch-down command for tick 0)")
            return (f"controller_id {controller_id} is not the bound controller "
                    f"({self.controller_id}): a stranger's command")
        return text

    def _decode(self, wire, data: bytes, topic: str):
        try:
            return wire.decode(data)
        except cdr.CodecError as e:
            self._undecodable(e, topic)
            return None

    def _undecodable(self, e: Exception, topic: str):
        self.n_refused += 1
        self.get_logger().error(f"a message on '{topic}' that does not decode: {e}",
                                throttle_duration_sec=1.0)

    def _on_hip(self, data: bytes, info=None):
        if self.finished:
            return
        try:
            run_id, controller_id, tick, tau = self._hip_fields(data)
        except cdr.CodecError as e:
            self._undecodable(e, T.HIP_TORQUE)
            return
        if run_id != self.run_id or controller_id != self.controller_id:
            if self.controller_id == UNBOUND and run_id == self.run_id and controller_id:
                # this run's, before a touch-down command for tick 0 binds its sender: kept
                # (bounded) in case it does
                held = self._pending_hip.get(controller_id)
                if held is None and len(self._pending_hip) < PENDING_MAX:
                    held = self._pending_hip[controller_id] = []
                if held is not None and len(held) < PENDING_PER:
                    held.append((tick, tau))
                    return
            self._refuse(CommandRefusal.HIP_TORQUE, CommandRefusal.STRANGER, tick,
                         self.plant.step, self._stranger_reason(run_id, controller_id),
                         controller_id)
            return
        p = self.plant
        if tick == p.k and tick and self._lockstep and not self.hip and not self.td \
                and abs(tau) <= self._tau_max and not p.awaiting_command:
            # the lockstep tick: its bound controller's valid torque for this tick, nothing
            # buffered, no touch-down command due (what _accept_hip and _try_advance would
            # do, without their checks of the cases ruled out here; NaN fails the bound)
            self.n_received += 1
            events = p.tick(tau)
            if events or self.recorder_gate is not None:
                self._publish_tick(events)
            else:    # _publish_tick without a recorder or an event: nothing else can end the
                self._send_state(p.k)           # episode or the step
            return
        # realtime: the latency from the time DDS received it (the loop takes it at the tick)
        self._accept_hip(tick, tau, info["received_timestamp"] * 1e-9 if info else time.time())

    def _accept_hip(self, tick: int, tau: float, wall: Optional[float] = None):
        if not tick:
            if tau == self._hip0:
                return        # a repeat of the answer to State 0 (binding handshake): not counted
            self._hip0 = tau
        self.n_received += 1
        k = self.plant.k
        if self.mode == "realtime":
            r = self.rt.on_hip(tick, tau, time.time() if wall is None else wall)
            if self.trace is not None:
                self.trace.add("hip", tick, 0.0 if wall is None else wall, time.time())
            if r is None:
                self._hip_wall, self._silent_logged = time.monotonic(), False
            else:
                self._refuse(CommandRefusal.HIP_TORQUE, getattr(CommandRefusal, r.cause), tick,
                             self.plant.step, r.reason, self.controller_id)
            return
        try:
            self.plant.validate_torque(tau)
        except CommandRefused as e:
            self._refuse(CommandRefusal.HIP_TORQUE, CommandRefusal.INVALID, tick, self.plant.step,
                         str(e), self.controller_id)
            return
        if tick < k:
            self.n_hip_late += 1
            return
        if tick > k + self.transport["transport.max_ahead"]:
            self._refuse(CommandRefusal.HIP_TORQUE, CommandRefusal.TOO_FAR_AHEAD, tick,
                         self.plant.step, self._ahead_reason(tick), self.controller_id)
            return
        if tick == k and not self.hip and not self.td and not self.plant.awaiting_command:
            # the lockstep tick: its torque, nothing buffered, no touch-down command due
            # (what _try_advance would do, without the buffers)
            self._publish_tick(self.plant.tick(tau))
            return
        self.hip.setdefault(tick, tau)
        if tick == k:
            self._try_advance()

    def _ahead_reason(self, tick: int):
        return lambda: (f"tick {tick} is more than transport.max_ahead = "
                        f"{self.transport['transport.max_ahead']} ticks ahead of the plant's tick "
                        f"{self.plant.k}")

    def _on_touchdown(self, data: bytes, info=None):
        if self.finished or data == self._td0:
            return            # ... or a repeat of the binding command (handshake): not counted
        msg = self._decode(self._td_wire, data, T.TOUCHDOWN)
        if msg is None:
            return
        p, tick = self.plant, msg.tick
        if msg.run_id != self.run_id or msg.controller_id != self.controller_id:
            if not (self.controller_id == UNBOUND and msg.run_id == self.run_id and msg.controller_id
                    and tick == 0 and p.k == 0 and self.started):
                self._refuse(CommandRefusal.TOUCHDOWN, CommandRefusal.STRANGER, tick, msg.step,
                             self._stranger_reason(msg.run_id, msg.controller_id),
                             msg.controller_id)
                return
            # the first touch-down command for tick 0 of this run: valid, it binds its sender
            c = touchdown_to_command(msg)
            cause, why = self._check_touchdown(c)
            if why:
                self.n_received += 1
                self._refuse(CommandRefusal.TOUCHDOWN, cause, tick, c.step, why, msg.controller_id)
                return
            self._td0 = data
            self._bind(msg.controller_id)
        self.n_received += 1
        c = touchdown_to_command(msg)
        if tick > p.k + self.transport["transport.max_ahead"]:
            self._refuse(CommandRefusal.TOUCHDOWN, CommandRefusal.TOO_FAR_AHEAD, tick, c.step,
                         self._ahead_reason(tick), self.controller_id)
            return
        if self.mode == "realtime":
            r = self.rt.on_touchdown(c, tick)
            if r is not None:
                self._refuse(CommandRefusal.TOUCHDOWN, getattr(CommandRefusal, r.cause), tick,
                             c.step, r.reason, self.controller_id)
            return
        if tick < p.k:
            self.n_td_late += 1
            return
        if tick == p.k:
            cause, why = self._check_touchdown(c)
            if why:
                self._refuse(CommandRefusal.TOUCHDOWN, cause, tick, c.step, why, self.controller_id)
                return
        self.td.setdefault(tick, c)
        if tick == p.k:
            self._try_advance()

    def _check_touchdown(self, c: Command):
        """(cause, reason) of refusing c at the plant's tick, or (0, '') if it is valid."""
        p = self.plant
        if not p.awaiting_command:
            return CommandRefusal.NOT_DUE, f"no touch-down command is due (step {p.step})"
        if c.step != p.step:
            return CommandRefusal.NOT_DUE, (f"touch-down command is for step {c.step}, the plant "
                                            f"is at step {p.step}")
        try:
            p.validate_command(c)
        except CommandRefused as e:
            return CommandRefusal.INVALID, str(e)
        return 0, ""

    def _subscribe_commands(self, msg_type, topic: str, handler, filtered: bool, ids):
        """A command reader of the loop: (subscription, whether an IDENTITY filter for ids
        is in effect on it, from its creation on)."""
        if not filtered:
            return self.loop.subscribe(msg_type, topic, T.COMMAND_QOS, handler, raw=True), False
        return subscribe_filtered(
            self, lambda t, name, qos: self.loop.subscribe(t, name, qos, handler, raw=True),
            msg_type, topic, T.COMMAND_QOS, IDENTITY, ids)

    def _filter_ids(self) -> tuple:
        # every controller of the run: binding changes no filter (see __init__)
        return (self.run_id, 1, U64_MAX)

    def _apply_filters(self):
        """The run_id changed before tick 0: the filters follow (their only change after
        creation, before any controller is bound)."""
        if not self.filtered:
            return
        ids = self._filter_ids()
        for sub in (self.sub_hip, self.sub_td):
            set_filter(sub.handle, IDENTITY, ids)
        for sub in self.audit_subs:
            set_filter(sub.handle, NOT_IDENTITY, ids)

    def audit(self, now: float, force: bool = False):
        """Take the strangers' commands (filtered apart in DDS): count them all, refuse them
        rate-limited (decoded by the same wire codec as the run's own commands)."""
        if (now < self._next_audit and not force) or not self.audit_subs:
            return
        self._next_audit = now + AUDIT_PERIOD
        for sub in self.audit_subs:
            data = sub.take(AUDIT_MAX)
            if not data or self.finished and not force:
                continue
            hip = sub.msg_type is HipTorqueCommand
            command, wire, topic = ((CommandRefusal.HIP_TORQUE, self._hip_wire, T.HIP_TORQUE)
                                    if hip else
                                    (CommandRefusal.TOUCHDOWN, self._td_wire, T.TOUCHDOWN))
            run = self.run_id
            for raw in data:
                m = self._decode(wire, raw, topic)
                if m is None:
                    continue
                if m.run_id == run and m.controller_id:
                    continue      # the run's: the other subscription has it too (sent while
                                  # the filters followed a new run_id)
                step = self.plant.step if hip else m.step
                self._refuse(command, CommandRefusal.STRANGER, m.tick, step,
                             self._stranger_reason(m.run_id, m.controller_id), m.controller_id)

    def destroy_node(self):
        for sub in self.audit_subs:
            sub.destroy()
        self.audit_subs = []
        return super().destroy_node()

    def _bind(self, controller_id: int):
        """Bind the run to this controller: from now on only its commands count."""
        self.controller_id = controller_id
        self._controller_gids = writer_gids(self, self.resolve_topic_name(T.HIP_TORQUE))
        held = self._pending_hip.pop(controller_id, [])
        others, self._pending_hip = self._pending_hip, {}
        self.get_logger().info(f"bound to the controller {controller_id} (run {self.run_id})")
        self._publish_status("running", "")
        for cid, commands in others.items():          # the run's other controllers: strangers
            for tick, _ in commands:
                self._refuse(CommandRefusal.HIP_TORQUE, CommandRefusal.STRANGER, tick,
                             self.plant.step, self._stranger_reason(self.run_id, cid), cid)
        for tick, tau in held:
            self._accept_hip(tick, tau)

    def controller_left(self) -> bool:
        """Every hip_torque writer there was when the controller was bound has left the graph
        (a killed controller leaves it after its participant lease: 2 s with the suite's DDS
        profile, ros/fastdds_profile.xml)."""
        present = writer_gids(self, self.resolve_topic_name(T.HIP_TORQUE))
        return bool(self._controller_gids) and not (self._controller_gids & present)

    def check_controller(self, now: float, silent: float) -> bool:
        """Called while the controller is silent: end the episode if it has left."""
        if silent < PEER_CHECK or now < self._next_peer_check or self.finished:
            return False
        self._next_peer_check = now + PEER_CHECK
        if not self.controller_left():
            return False
        self.get_logger().warning(f"controller lost: "
                                  f"{graph_view(self, self.resolve_topic_name(T.HIP_TORQUE))}")
        self.finish("error", f"the controller (controller_id {self.controller_id}) left the graph "
                             f"at tick {self.plant.k}, {silent:.1f} s after its last command "
                             "(its process ended or was killed)",
                    EpisodeStatus.CAUSE_CONTROLLER_LOST)
        return True

    def _try_advance(self):
        """Lockstep: integrate tick k once every command due for it is there (and the
        following ticks, if their commands were buffered already)."""
        while not self.finished and self._advance_once():
            pass

    def _advance_once(self) -> bool:
        p = self.plant
        k = p.k
        if p.awaiting_command:
            c = self.td.get(k)
            if c is None:
                return False
            del self.td[k]
            try:
                p.apply_command(c)
            except CommandRefused as e:
                self._refuse(CommandRefusal.TOUCHDOWN, CommandRefusal.INVALID, k, c.step, str(e),
                             self.controller_id)
                return False
        elif k in self.td:
            c = self.td.pop(k)
            self._refuse(CommandRefusal.TOUCHDOWN, CommandRefusal.NOT_DUE, k, c.step,
                         f"no touch-down command is due (step {p.step})", self.controller_id)
        tau = self.hip.get(k)
        if tau is None:
            return False
        events = p.tick(tau)
        self.hip.pop(k, None)
        self.td.pop(k, None)
        self._publish_tick(events)
        return True

    def realtime_tick(self):
        """Realtime: integrate tick k now, with what has arrived (tslip_vp.ros.realtime)."""
        now = time.monotonic()
        silent = now - max(self._hip_wall, self.t_start)
        if self.check_controller(now, silent):
            return
        if silent > self.transport["transport.command_timeout"] and not self._silent_logged:
            self._silent_logged = True
            self.get_logger().warning(f"no hip torque command for {silent:.1f} s "
                                      f"(transport.command_timeout): zero hip torque")
            self._publish_status("waiting", "no hip torque command: zero hip torque")
        self._publish_tick(self.rt.tick())

    def status_in_slack(self, pacer: Pacer):
        """Realtime: the step's status, due since its apex tick, goes out once the controller
        has answered the current state and STATUS_SLACK of the period is left: its write then
        delays neither the plant's next state nor the controller's answer (nor do its readers'
        deserializations, the controller's among them). Until then it waits on the readers
        (the answer is taken as at a deadline); a later period is tried if this one has no
        such slack, and after STATUS_DEFER ticks it goes out whatever is left."""
        k, rt, loop = self.plant.k, self.rt, self.loop
        left = pacer.wait(time.monotonic())
        while rt.hip_newest < k and left > STATUS_SLACK and not self.finished:
            loop.spin_once(left - STATUS_SLACK)
            left = pacer.wait(time.monotonic())
        if (left > STATUS_SLACK and rt.hip_newest >= k) or k - self.status_due >= STATUS_DEFER:
            self.status_due = -1
            self._publish_status("running", "")

    # -- waiting and the end --------------------------------------------------------
    def waiting_for(self) -> str:
        p, k = self.plant, self.plant.k
        what = []
        if k not in (self.rt.hip if self.mode == "realtime" else self.hip):
            what.append(f"the hip torque command for tick {k}")
        if p.awaiting_command and (self.mode == "realtime" or k not in self.td):
            what.append(f"the touch-down command for step {p.step} (tick {k})")
        return " and ".join(what) or f"the commands for tick {k}"

    def check_wait(self, now: float):
        """Lockstep: log a long wait, end the episode after transport.command_timeout."""
        if now >= self._next_audit:
            self.audit(now)
        if self.finished or not self.started:
            return
        waited = now - self._tick_wall
        timeout = self.transport["transport.command_timeout"]
        if self.check_controller(now, waited):
            return
        if waited > timeout:
            foreign = self.n_foreign - self._foreign_at_wait
            if foreign >= STRANGER_FLOOD:
                self.finish("error", f"no valid command within transport.command_timeout = "
                                     f"{timeout} s (waited for {self.waiting_for()}) while "
                                     f"{foreign} commands of strangers were refused",
                            EpisodeStatus.CAUSE_STRANGER_FLOOD)
            else:
                self.finish("error", f"no valid command within transport.command_timeout = "
                                     f"{timeout} s: waited for {self.waiting_for()}",
                            EpisodeStatus.CAUSE_COMMAND_TIMEOUT)
        elif waited > self.transport["transport.wait_log"] and not self._wait_logged:
            self._wait_logged = True
            self.get_logger().warning(f"waiting for {self.waiting_for()} ({waited:.1f} s, "
                                      f"timeout {timeout} s)")
            self._publish_status("waiting", f"waiting for {self.waiting_for()}")

    def finish(self, status: str, reason: str, cause: Optional[int] = None):
        if self.finished:
            return
        self.audit(time.monotonic(), force=True)      # the last strangers are counted too
        self.finished = True
        self.final_status, self.final_reason = status, reason
        self.final_cause = FINAL_CAUSES.get(status, EpisodeStatus.CAUSE_ERROR) if cause is None \
            else cause
        self._publish_status(status, reason, final=True)
        p = self.plant
        wall = self.wall_time()
        self.cpu_time = time.process_time() - self.cpu_start if self.t_start is not None else 0.0
        text = (f"plant: {status}{': ' + reason if reason else ''} after {self.steps_done} steps, "
                f"{p.k} ticks, {float(p.S[L.T]):.3f} s simulated, {wall:.2f} s wall, "
                f"{self.cpu_time:.2f} s cpu ({self.mode}"
                f"{', %.0f ticks/s' % (p.k / wall) if wall > 0 else ''}); commands: "
                f"{self.n_received} received, {self.n_refused} refused, {self.n_foreign} "
                f"of strangers; {realtime_text(self._counts())}"
                f"{'; ' + self.cpu_latency.text() if self.cpu_latency is not None else ''}")
        (self.get_logger().info if status == "completed" else self.get_logger().error)(text)

    def wall_time(self) -> float:
        """Wall-clock time since tick 0; realtime: the paced span (Pacer.span), which ends with
        the last tick's period, not with whatever delayed this process afterwards."""
        if self.t_start is None:
            return 0.0
        if self.pacer is not None:
            return self.pacer.span(time.monotonic())
        return time.monotonic() - self.t_start

    def _counts(self) -> Dict[str, float]:
        """The late/missing counters, overruns and latency (EpisodeStatus field names)."""
        c = dict(hip_torques_late=self.n_hip_late, hip_torques_missing=0,
                 touchdowns_too_late=self.n_td_late,
                 touchdowns_missing=0, overruns=0, overrun_max=0.0, latency_p50=0.0,
                 latency_p99=0.0, latency_max=0.0, period=1.0 / self.rate)
        if self.mode == "realtime":
            rt, lat = self.rt, self.rt.latency
            c.update(hip_torques_late=rt.hip_late, hip_torques_missing=rt.hip_missing,
                     hip_newest=rt.hip_newest,
                     touchdowns_too_late=rt.td_too_late, touchdowns_missing=rt.td_missing,
                     latency_p50=lat.quantile(0.5), latency_p99=lat.quantile(0.99),
                     latency_max=lat.max)
            if self.pacer is not None:
                c.update(overruns=self.pacer.overruns, overrun_max=self.pacer.overrun_max,
                         overrun_lost=self.pacer.lost)
        return c

    def _publish_status(self, status: str, reason: str, final: bool = False):
        m = EpisodeStatus()
        tick_stamp(m.header.stamp, self.plant.k, self.rate)
        m.contract_version, m.run_id = EpisodeStatus.CONTRACT_VERSION, self.run_id
        m.controller_id, m.start_time = max(0, self.controller_id), self.start_time
        m.code = T.STATUS_CODES[status]
        m.status, m.reason, m.final, m.mode = status, reason, final, self.mode
        if final:
            m.cause = self.final_cause
        m.steps, m.ticks, m.sim_time = self.steps_done, self.plant.k, float(self.plant.S[L.T])
        m.wall_time = self.wall_time()
        m.commands_received, m.commands_refused = self.n_received, self.n_refused
        m.commands_foreign = self.n_foreign
        c = self._counts()
        m.hip_torques_late, m.hip_torques_missing = c["hip_torques_late"], c["hip_torques_missing"]
        m.touchdowns_too_late, m.touchdowns_missing = (c["touchdowns_too_late"],
                                                       c["touchdowns_missing"])
        m.overruns, m.overrun_max = c["overruns"], c["overrun_max"]
        m.latency_p50, m.latency_p99, m.latency_max = (c["latency_p50"], c["latency_p99"],
                                                       c["latency_max"])
        if self.trace is None:
            self.pub_status.publish(m)
            return
        t0 = time.monotonic()
        self.pub_status.publish(m)
        self.trace.add("status", self.plant.k, t0, time.monotonic())

    def flush(self, timeout: float = FLUSH_TIMEOUT):
        """Wait (at most `timeout` in all) until the last messages are acknowledged.

        The suite's writers ask for acknowledgements every 0.1 s (ros/fastdds_profile.xml:
        a sample lost in transport is repaired that fast), so a living reader acknowledges
        well within the bound; a dead reader (a killed viewer whose participant has not
        timed out yet) never does, and only costs the bound: the plant exits within about
        `timeout` of the end of its episode whoever has died. (A reader the plant's writers
        have not matched yet is not waited for: nothing says it exists.)"""
        if not wait_all_acked((self.pub_status, self.pub_summary, self.pub_state,
                               self.pub_contact, self.pub_clock), timeout):
            self.get_logger().warning(
                f"not every reader acknowledged the last messages within {timeout} s (a dead, "
                f"stuck or slow one may miss them; the final status had "
                f"{self.pub_status.get_subscription_count()} matched readers)")


def precise_sleep():
    """Timed sleeps of this thread end within ~1 us of their time, not Linux's default 50 us
    timer slack (prctl PR_SET_TIMERSLACK); nothing happens where that is not available."""
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(29, 1000, 0, 0, 0)
    except (OSError, AttributeError):
        pass


def run(node: PlantNode, stop: StopFlag) -> int:
    loop = node.loop
    log = node.get_logger()
    t0 = time.monotonic()
    dt = node.transport["transport.discovery_timeout"]
    settle = None
    while not stop and node.conflict is None:
        missing = node.discovery_missing()
        now = time.monotonic()
        if not missing:
            # another plant's status writer is matched but its status not in yet: wait a
            # moment for it (bounded), so the tie-break sees it before tick 0
            if not node.unheard_plants():
                break
            settle = settle or now
            if now - settle > SETTLE_TIMEOUT:
                break
        if now - t0 > dt:
            node.finish("error", f"discovery timeout after {dt} s: still waiting for {_and(missing)}",
                        EpisodeStatus.CAUSE_DISCOVERY_TIMEOUT)
            return 2
        loop.spin_once(0.05)
        node.audit(time.monotonic())
    if node.conflict is not None:
        return give_way(node)
    if stop:
        missing = node.discovery_missing()      # what held tick 0 back (a slow peer?)
        node.finish("error", f"interrupted by {stop.describe()} before tick 0"
                    + (f" (still waiting for {_and(missing)})" if missing else ""),
                    SIGNAL_CAUSES.get(stop.name))
        return 2
    log.info(f"discovered the controller after {time.monotonic() - t0:.2f} s; "
             f"running {node.scenario.n_steps} steps ({node.mode})")
    # what start-up made is never garbage: out of the collector's way for the run
    gc.collect()
    gc.freeze()
    node.start()
    if node.mode == "lockstep":
        check = 0.0
        while not node.finished and not stop and node.conflict is None:
            loop.spin_once(0.05)
            now = time.monotonic()
            if now >= check:      # not after every tick: its timeouts are seconds
                check = now + CHECK_PERIOD
                node.check_wait(now)
    else:
        # the wall clock starts once the controller has answered tick 0 (touch-down command
        # for step 0 and hip torque): its start-up is not counted as late commands
        rt = node.rt
        # idle CPUs that wake a sleeping tick within the bound (CpuLatency), until exit
        node.cpu_latency = CpuLatency(node.transport["transport.cpu_latency_us"]).log(log)
        while not node.finished and not stop and node.conflict is None \
                and not (rt.ready() and 0 in rt.hip):
            loop.spin_once(0.05)
            node.check_wait(time.monotonic())
        # a robot's fixed-rate loop: sleep to the deadline, take whatever has arrived, tick
        # (one wake-up per tick; the latency is measured from DDS's reception time)
        precise_sleep()
        slack_gc = SlackGC()
        trace = node.trace
        pacer = node.pacer = Pacer(1.0 / node.rate, time.monotonic())
        node.t_start = pacer.deadline            # wall_time counts the paced ticks
        while not node.finished and not stop and node.conflict is None:
            now = time.monotonic()
            wait = pacer.wait(now)
            if wait > 0.0:
                time.sleep(wait)
                continue
            deadline = pacer.deadline
            # at the deadline only the commands (each take costs, even of nothing) ...
            loop.take(node.sub_hip)
            loop.take(node.sub_td)
            if node.finished:
                break
            pacer.started(now)
            if trace is not None:
                k, missing, steps, taken = (node.plant.k, rt.hip_missing, node.steps_done,
                                            time.monotonic())
            node.realtime_tick()
            # ... the state is out: the other topics (another plant's status), services, the
            # strangers' audit and the garbage collector take the rest of the period
            loop.take_all()
            loop.serve()
            node.audit(time.monotonic())
            if trace is not None:
                t_gc = time.monotonic()
                slack_gc()
                trace.add("tick", k, deadline, now, taken, node._tick_wall,
                          rt.hip_missing - missing, node.steps_done - steps,
                          time.monotonic() - t_gc)
            else:
                slack_gc()
            if node.status_due >= 0 and not node.finished:
                node.status_in_slack(pacer)
    if node.conflict is not None and not node.finished:
        return give_way(node)
    if stop and not node.finished:
        node.finish("error", f"interrupted by {stop.describe()}", SIGNAL_CAUSES.get(stop.name))
    return T.EXIT_CODES[node.final_status]


def give_way(node: PlantNode) -> int:
    reason = node.conflict_reason()
    node.get_logger().fatal(reason)
    node.finish("error", reason, EpisodeStatus.CAUSE_PLANT_CONFLICT)
    return 2


def _and(items: List[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def main(args=None) -> int:
    exit_now(_main(args))


def _main(args=None) -> int:
    argv = list(sys.argv if args is None else args)
    stop = StopFlag()
    node = None
    try:
        try:
            init_rclpy(argv)
        except Exception as e:       # rcl could not parse a parameter file or an argument
            return start_error("plant", e)
        try:
            node = PlantNode()
            check_sections_apply(node, "plant", argv)
        except (ParameterError, cdr.CodecError) as e:
            rclpy.logging.get_logger("plant").fatal(str(e))
            return 2
        code = run(node, stop)
        if node.trace is not None:
            node.trace.write()
        if node.cpu_latency is not None:
            node.cpu_latency.close()     # the run is over (the kernel drops it on exit anyway)
        node.flush()
        return code
    finally:
        if node is not None and node.cpu_latency is not None:
            node.cpu_latency.close()
        if node is not None:
            node.loop.destroy()
        if node is not None:
            node.destroy_node()
        shutdown_rclpy()


if __name__ == "__main__":
    from .entry import run as _run
    sys.exit(_run("plant"))
