"""The controller node (`ros2 run tslip_vp controller`): VP control over DDS.

Wraps tslip_vp.core.engine.Controller. It answers every State k with a
HipTorqueCommand(tick=k) (the sampled VP law; 0 in flight). At tick 0 it builds
the controller from that state (the initial apex) and also sends the configured
touch-down command for step 0 (sent again while a command reader that matched after them
may be the plant's, until a State of a later tick arrives: the binding handshake,
CONTRACT.md); at an apex tick (a state whose step index
increased) it answers the hip torque at once (in flight it is 0, whatever the apex
laws give: Controller.torque_needs_apex), then applies the apex laws to the APEX
ContactEvent of that step and sends the TouchdownCommand. State and contact topics
arrive in any order: states are queued and answered in tick order, each apex
state's touch-down command once its APEX event is there. It exits when the plant's
final EpisodeStatus arrives (or on Ctrl-C / SIGTERM).

The per-tick traffic is CDR bytes (tslip_vp.ros.wire): states and contact events are
taken raw and decoded by the generated codec, hip torques and touch-down commands published as
bytes; every other node sees ordinary messages. One wait set takes everything ready
at once (takeloop.TakeLoop); services and parameters are served between waits.

Run identity (CONTRACT.md): it answers one plant run, transport.run_id if set,
else the run of the first State of tick 0 it receives; it ignores every message of
another run (latched ones included). Every command carries that run_id and this
process's random controller_id.

Parameters: the `/**` (model.*, of which it uses d_hip) and `controller`
(every ControllerParams field) sections of a scenario file; use_sim_time
(default true: it follows the plant's clock), and transport.*:

  transport.wait_for           command topics that must have this many subscribers before
                               the first answer ("name" or "name:count")
  transport.run_id             the plant run to answer; 0 (default): the first run whose
                               State of tick 0 arrives
  transport.discovery_timeout  [s] give up (exit 2) if no State of its run arrives (default 30;
                               counted from the plant's latest starting status, if any, and
                               not while that says it warms up and the plant is in the graph)
  transport.plant_timeout      [s] give up (exit 2) when its plant has been silent this long
                               (default 10); a plant that leaves the graph (killed: its
                               participant lease, 2 s) ends the controller sooner
  transport.dds_filters        true: with transport.run_id given, other runs' states and contact
                               events are also kept off their readers inside DDS (content
                               filters, set when the readers are created: CPU per sample in
                               the plant); default false: checked here
  transport.cpu_latency_us     [us] in a realtime run (its plant's status says so): a PM QoS
                               CPU latency request held until exit (/dev/cpu_dma_latency, needs
                               root; refused: logged); < 0: none (default 0)

Exit status: 0 the episode ended (or Ctrl-C / SIGTERM), 2 invalid parameter, no plant,
plant lost or silent.
"""
from __future__ import annotations

import gc
import sys
import time
from collections import deque
from typing import Dict

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter

from tslip_vp_msgs.msg import ContactEvent, EpisodeStatus, HipTorqueCommand, State, TouchdownCommand

from ..config import scenario_from_sections, unflatten
from ..core import layout as L
from ..core.apex import ApexInfo
from ..core.engine import Controller
from ..core.params import ParameterError
from ..parameters import CONTROLLER_TRANSPORT
from . import topics as T
from . import cdr
from .takeloop import TakeLoop, bytes_publisher, publish_waiting, wait_all_acked
from .common import (RCLPY_PARAMETERS, StopFlag, check_cpu, check_cpu_latency, check_flag,
                     check_run_id, check_seconds, graph_view, pin_to_cpu, writer_gids,
                     check_sections_apply, controller_defaults,
                     declare_all, describe_error, exit_now, init_rclpy, overridden_names,
                     param_values, shared_defaults, shutdown_rclpy, start_error)
from .convert import contact_to_apex, state_to_obs
from .filters import RUN, matched_events, new_matches, subscribe_filtered
from .realtime import CpuLatency, TickTrace
from .wire import ContactWire, HipWire, StateWire, TouchdownWire

# transport.* defaults and every description: tslip_vp/parameters.py
TRANSPORT_DEFAULTS = CONTROLLER_TRANSPORT
PER_SUB = 64            # messages taken from one subscription before the next one's turn
PEER_CHECK = 0.25       # [s] a silent plant: look in the graph this often whether it left
CHECK_PERIOD = 0.01     # [s] a missing, silent or gone plant checked this often


# the realtime trace's tables (TickTrace; time.time() throughout): per hip torque sent (the
# State's source and reception times, its take, the answer out, its step), per
# touch-down command sent, per contact event taken, per garbage collection (start, end)
CONTROLLER_TRACE = {"hip": ("tick", "source", "received", "taken", "sent", "step"),
                    "touchdown": ("tick", "sent"),
                    "contact": ("type", "tick", "received", "taken", "done"),
                    "gc": ("generation", "start", "end")}


def check_transport(node) -> Dict[str, object]:
    t = {n: node.get_parameter(n).value for n in TRANSPORT_DEFAULTS}
    check_run_id(t, "the run of the first State of tick 0")
    check_seconds(t, ("transport.discovery_timeout", "transport.plant_timeout"))
    check_flag(t, "transport.dds_filters")
    check_cpu_latency(t)
    check_cpu(t)
    return t


class ControllerNode(Node):
    def __init__(self):
        super().__init__("controller")
        if "use_sim_time" not in overridden_names(self):
            self.set_parameters([Parameter("use_sim_time", value=True)])
        self._shared, self._ctrl = shared_defaults(), controller_defaults()
        declare_all(self, "controller", (self._shared, self._ctrl, TRANSPORT_DEFAULTS),
                    RCLPY_PARAMETERS)
        self.cp, self.d_hip, self.c_model = self._build()
        self.transport = check_transport(self)
        pin_to_cpu(self.transport["transport.cpu"], self.get_logger())

        self._warm_up()
        self.pub_hip = self.create_publisher(HipTorqueCommand, T.HIP_TORQUE, T.COMMAND_QOS)
        self.pub_td = self.create_publisher(TouchdownCommand, T.TOUCHDOWN, T.COMMAND_QOS)
        self._put = {pub: bytes_publisher(pub) for pub in (self.pub_hip, self.pub_td)}
        self.wait_for = self._parse_wait_for(self.get_parameter("transport.wait_for").value)
        self.loop = TakeLoop(self, per_sub=PER_SUB)
        # the plant run it answers: given, or that of the first State of tick 0. Checked
        # here on every message; given, also inside DDS (filters.py) on its statuses, and
        # with transport.dds_filters on its states and contact events too
        self.run_id = self.transport["transport.run_id"]
        dds = self.transport["transport.dds_filters"]
        self.sub_state = self._subscribe(State, T.STATE, T.STREAM_QOS, self._on_state,
                                         True, dds)
        self.sub_contact = self._subscribe(ContactEvent, T.CONTACT, T.STREAM_QOS,
                                           self._on_contact, True, dds)
        # the statuses: taken every 0.1 s (TakeLoop.serve), not waited on: none needs an
        # answer within a tick, and each reader waited on costs every tick
        self.sub_status = self._subscribe(EpisodeStatus, T.EPISODE_STATUS, T.STATUS_QOS,
                                          self._on_status, False, True, wait=False)
        # the codec follows the installed .msg files and must match the type support in use
        cdr.check_endpoints(self, [self.pub_hip, self.pub_td, self.sub_state, self.sub_contact])
        self._state_wire, self._hip_wire, self._td_wire = StateWire(), HipWire(), TouchdownWire()
        self._contact_wire = ContactWire()
        self.n_undecodable = 0
        self.ctrl = None
        self.controller_id = T.new_id()
        self._hip_wire.set_ids(self.run_id, self.controller_id)
        self._td_wire.set_ids(self.run_id, self.controller_id)
        self.last_tick, self.n_foreign = -1, 0   # the last state of its run; others' ignored
        self._plant_gids = set()                 # the plant's state writers in the graph
        self._last_state_info = None             # rmw's message info of its run's last State
        self.t_created = time.monotonic()
        self._heard, self._heard_tick = self.t_created, -1
        self._plant_warming = False              # its plant said it loads its kernel
        self.cpu_latency = None                  # a realtime run's PM QoS request, until exit
        self._next_peer_check = 0.0
        self.failure = ""                        # why it gave up (exit 2)
        self.last_step = -1
        self.queue = deque()                     # (tick, obs, stamp) in arrival (= tick) order
        self._answered = -1                      # a new step's state answered before its apex
        self.apex: Dict[int, ApexInfo] = {}      # step -> APEX event not yet used
        self.outbox = []                         # answers held until the plant is matched
        self.matched = False
        # the answers to the first State, sent again while a reader that matched after them
        # may be the plant's (binding handshake, repeat_first)
        self._first, self._first_tick = [], -1
        self._matches = matched_events((self.pub_hip, self.pub_td))
        self.finished = False
        self.final = None
        self.trace = None                        # realtime, TSLIP_VP_RT_TRACE: start_trace
        self.add_on_set_parameters_callback(self._on_set_parameters)

    def _parse_wait_for(self, items):
        pubs = {T.HIP_TORQUE: self.pub_hip, T.TOUCHDOWN: self.pub_td}
        out = []
        for item in list(items or []):
            name, _, count = str(item).partition(":")
            n = int(count) if count.isdigit() else (1 if not count else -1)
            if name not in pubs or n < 1:
                raise ParameterError(f"parameter 'transport.wait_for' entry {item!r} must be "
                                     f"'topic' or 'topic:count' with a topic in {sorted(pubs)}")
            out.append((pubs[name], n))
        return out

    def _warm_up(self):
        """Load the compiled hip law now, not while answering the first state (in realtime
        mode that first answer would be ~0.5 s late)."""
        import numpy as np
        obs = np.zeros(L.N_O)
        obs[L.O_Y], obs[L.O_TH] = 1.0, 1.5
        c = Controller(self.cp, self.d_hip, obs, self.c_model)
        obs[L.O_PHASE], obs[L.O_FX], obs[L.O_FY], obs[L.O_FAX] = 1.0, 0.1, 0.0, 100.0
        c.hip_torque(obs)

    def _build(self, changes=None):
        shared = unflatten(param_values(self, self._shared, changes))
        ctrl = param_values(self, self._ctrl, changes)
        try:
            sc = scenario_from_sections(shared, {}, ctrl)
        except ParameterError as e:
            raise ParameterError(describe_error(e)) from None
        return sc.controller, sc.model.d_hip, sc.model.c

    def _on_set_parameters(self, params) -> SetParametersResult:
        changes = {p.name: p.value for p in params}
        try:
            cp, d_hip, c_model = self._build(changes)
        except ParameterError as e:
            return SetParametersResult(successful=False, reason=str(e))
        fixed = sorted(set(changes) - RCLPY_PARAMETERS)
        if fixed and self.ctrl is not None:
            return SetParametersResult(successful=False, reason=(
                f"the episode is running: {', '.join(repr(n) for n in fixed)} "
                f"{'is' if len(fixed) == 1 else 'are'} fixed for the episode"))
        self.cp, self.d_hip, self.c_model = cp, d_hip, c_model
        return SetParametersResult(successful=True)

    # -- answers ------------------------------------------------------------------
    def _send(self, pub, msg):
        if self.matched:
            self._put[pub](msg)
            return
        self.outbox.append((pub, msg))
        self.flush_outbox()

    def flush_outbox(self):
        """Hold answers until both command publishers are matched with the plant."""
        if not self.matched:
            if self.pub_hip.get_subscription_count() < 1 or self.pub_td.get_subscription_count() < 1:
                return
            if any(pub.get_subscription_count() < n for pub, n in self.wait_for):
                return
            self.matched = True
            new_matches(self._matches)         # from here on a new reader may have missed them
        for pub, msg in self.outbox:
            publish_waiting(pub, msg)
        self.outbox.clear()

    def repeat_first(self):
        """The binding handshake: send the answers to the first State again whenever a
        reader matched a command writer after they went out, until a State of a later tick
        shows the plant has them. A matched count says how many readers, not whose: it may
        be another node's (a recorder, `ros2 topic echo`), the plant's strangers' reader of
        transport.dds_filters, or a reader Fast DDS re-created when its first content
        filter was set; the plant's own may match only after the answers went out
        (volatile: it never gets them). The plant ignores an exact repeat (CONTRACT.md)."""
        if not self._first or not self.matched:
            return
        if self.last_tick > self._first_tick or self.finished:
            self._first = []
        elif new_matches(self._matches):
            self._send_first_again("a command reader matched after they went out")

    def _send_first_again(self, why: str):
        self.get_logger().info(f"the answers to the State of tick {self._first_tick} sent "
                               f"again: {why}")
        for pub, msg in self._first:
            publish_waiting(pub, msg)

    def start_trace(self):
        """A realtime run with TSLIP_VP_RT_TRACE set: record every answer (TickTrace)."""
        self.trace = TickTrace.from_env("controller", CONTROLLER_TRACE)
        if self.trace is None:
            return
        self._traced: Dict[int, tuple] = {}      # tick -> (source, received, taken) of its State
        self._gc_start = 0.0

        def on_gc(phase, info, trace=self.trace):
            if phase == "start":
                self._gc_start = time.time()
            else:
                trace.add("gc", info["generation"], self._gc_start, time.time())
        gc.callbacks.append(on_gc)

    def _on_state(self, data: bytes, info=None):
        if self.finished:
            return
        taken = time.time() if self.trace is not None else 0.0
        try:
            run_id, tick, stamp, obs = self._state_wire.decode(data)
        except cdr.CodecError as e:
            self.n_undecodable += 1
            self.get_logger().error(f"a State that does not decode: {e}", throttle_duration_sec=1.0)
            return
        if run_id != self.run_id:
            if self.run_id or tick != 0:
                self.n_foreign += 1             # another run's, or one already under way
                return
            self._bind(run_id)
        self.last_tick = tick
        self._last_state_info = info        # its reception time, for a "plant lost" log
        if taken and info:
            if len(self._traced) > 1000:
                self._traced.clear()
            self._traced[tick] = (info["source_timestamp"] * 1e-9,
                                  info["received_timestamp"] * 1e-9, taken)
        if not self.queue and self.ctrl is not None and obs.item(L.O_STEP) == self.last_step:
            self._answer(tick, obs, stamp)   # a state of the current step, none waiting
            return
        self.queue.append((tick, obs, stamp))
        self._drain()

    def _subscribe(self, msg_type, topic: str, qos, handler, raw: bool, filtered: bool,
                   wait: bool = True):
        """A reader of the loop; if `filtered` and the run is given, one that passes only
        that run's messages, from its creation on (filters.subscribe_filtered; where the RMW
        has no content filtering, an ordinary one: the checks here remain). A run found at
        its first State is checked here only: a filter changed later, while the plant
        publishes, is what Fast DDS 2.14 crashes on (CONTRACT.md, "Run identity").
        `state` and `contact` are filtered only with transport.dds_filters: a filter costs
        the plant a deserialization of every sample it writes there (State: about +100 us
        per tick; ContactEvent: ~0.3 ms measured, before the State of its tick, in a
        realtime period of 1 ms), and the run_id check here is an integer compare."""
        if not (filtered and self.run_id):
            return self.loop.subscribe(msg_type, topic, qos, handler, raw=raw, wait=wait)
        return subscribe_filtered(
            self, lambda t, name, q: self.loop.subscribe(t, name, q, handler, raw=raw,
                                                         wait=wait),
            msg_type, topic, qos, RUN, (self.run_id, self.run_id))[0]

    def _bind(self, run_id: int):
        self.run_id = run_id
        self._hip_wire.set_ids(run_id, self.controller_id)
        self._td_wire.set_ids(run_id, self.controller_id)
        self.get_logger().info(f"answering the plant run {run_id} (controller_id "
                               f"{self.controller_id})")

    def _on_contact(self, data: bytes, info=None):
        if self.trace is None or not info:
            self._contact(data)
            return
        taken = time.time()
        msg = self._contact(data)
        if msg is not None:
            self.trace.add("contact", msg.type, msg.tick, info["received_timestamp"] * 1e-9,
                           taken, time.time())

    def _contact(self, data: bytes):
        try:
            msg = self._contact_wire.decode(data)
        except cdr.CodecError as e:
            self.n_undecodable += 1
            self.get_logger().error(f"a ContactEvent that does not decode: {e}",
                                    throttle_duration_sec=1.0)
            return None
        if self.finished or msg.run_id != self.run_id:
            return msg
        if msg.type == ContactEvent.APEX:
            self.apex[msg.step] = contact_to_apex(msg)
            self._drain()
        elif msg.type == ContactEvent.TOUCHDOWN and self.ctrl is not None:
            # the touch-down's state (kinematics: the foot where it met the ground), for a
            # controller without a ground input (ground_input 'touchdown')
            self.ctrl.on_touchdown(state_to_obs(msg.state))
        return msg

    def _drain(self):
        q = self.queue
        while q:
            tick, obs, stamp = q[0]
            step = int(obs[L.O_STEP])
            if self.ctrl is None:
                self.cpu_start = time.process_time()
                if tick != 0:
                    self.get_logger().warning(f"first state is tick {tick}, not 0: the run will "
                                              "not match the in-process engine")
                self.ctrl = Controller(self.cp, self.d_hip, obs, self.c_model)
                self._plant_gids = writer_gids(self, self.sub_state.topic_name)
                self.last_step = step
                self._first, self._first_tick = [(self.pub_td, self._touchdown(
                    self.ctrl.command, tick, stamp))], tick
                self._send(*self._first[0])
            td = None
            if step > self.last_step:
                # a new step's first state (its apex) is in flight, where the hip torque does
                # not depend on the apex laws (Controller.torque_needs_apex): it is answered
                # at once, due at the next deadline, while the touch-down command may come
                # any time of the flight, once the step's APEX event is here
                if tick != self._answered and not self.ctrl.torque_needs_apex(obs):
                    self._answer(tick, obs, stamp)
                    self._answered = tick
                a = self.apex.pop(step, None)
                if a is None:
                    return                   # the APEX event of this step is not here yet
                cmd = self.ctrl.on_apex(a)
                self.last_step = step
                td = self._touchdown(cmd, tick, stamp)
            if tick != self._answered:
                self._answer(tick, obs, stamp)
            if td is not None:
                self._send(self.pub_td, td)
                if self.trace is not None:
                    self.trace.add("touchdown", tick, time.time())
            q.popleft()

    def _answer(self, tick, obs, stamp):
        """The hip torque for State `tick`."""
        hip = self._hip_wire.encode(tick, stamp, self.ctrl.hip_torque(obs))
        self._send(self.pub_hip, hip)
        if self.trace is not None:
            src, rx, taken = self._traced.pop(tick, (0.0, 0.0, 0.0))
            self.trace.add("hip", tick, src, rx, taken, time.time(), float(obs[L.O_STEP]))
        if tick == self._first_tick and len(self._first) == 1:
            self._first.append((self.pub_hip, hip))

    def _touchdown(self, cmd, tick, stamp) -> bytes:
        return self._td_wire.encode(cmd, tick, stamp)

    def _on_status(self, msg: EpisodeStatus, info=None):
        if msg.code == EpisodeStatus.STARTING and self.ctrl is None and \
                (msg.run_id == self.run_id or not self.run_id):
            # a plant (of its run, or any while it has none) exists: the discovery timeout
            # counts from its latest status, and not while it loads or compiles its kernel
            self._heard = time.monotonic()
            self._plant_warming = msg.reason == T.WARMING_UP
        if msg.run_id != self.run_id or not self.run_id:
            return                               # another run's (a latched one, maybe)
        if msg.mode == "realtime" and self.cpu_latency is None and not msg.final:
            self.cpu_latency = CpuLatency(self.transport["transport.cpu_latency_us"]).log(
                self.get_logger())
            self.start_trace()
        if msg.code == EpisodeStatus.WAITING and self._first and self.matched and \
                msg.ticks == self._first_tick and self.last_tick == self._first_tick:
            # lost on the way however (e.g. a flood of the run's other controllers
            # overflowing the plant's reader before it binds): the plant says it still waits
            self._send_first_again(f"the plant waits: {msg.reason}")
        if msg.final and not self.finished:
            self.finished = True
            self.final = msg
            cpu = time.process_time() - self.cpu_start if self.ctrl is not None else 0.0
            # whether it ever had a State of its run, and its last: a plant that waited for
            # the answers to State 0 says which side lost what
            got = (f"last State received: tick {self.last_tick}" if self.ctrl is not None
                   else "no State of its run received")
            self.get_logger().info(f"episode ended: {msg.status}"
                                   f"{': ' + msg.reason if msg.reason else ''} "
                                   f"({msg.steps} steps, {msg.ticks} ticks, {cpu:.2f} s cpu; "
                                   f"{got})")

    def destroy_node(self):
        for ev in self._matches:
            ev.destroy_when_not_in_use()
        self._matches = []
        return super().destroy_node()

    # -- a plant missing, silent or gone ------------------------------------------------
    def check_plant(self, now: float):
        """Give up (self.failure) when no plant run shows up, or the bound one has gone."""
        if self.finished:
            return              # the final status is in: the plant may leave, as it does
        if self.last_tick != self._heard_tick:
            self._heard, self._heard_tick = now, self.last_tick
            return
        if self.ctrl is None and self._plant_warming and \
                self.count_publishers(self.sub_status.topic_name):
            self._heard = now                    # ... while it is in the graph
            return
        silent = now - self._heard
        if self.ctrl is None:
            dt = self.transport["transport.discovery_timeout"]
            if silent > dt:
                run = f"run {self.run_id}" if self.run_id else "any run"
                ns = self.get_namespace()
                seen = (f" ({self.n_foreign} states of other runs ignored)" if self.n_foreign
                        else "")
                self.failure = (f"no plant: no State of tick 0 of {run} on "
                                f"'{self.sub_state.topic_name}' within transport.discovery_timeout"
                                f" = {dt} s{seen}; is a plant running in namespace '{ns}'?")
            return
        if silent < PEER_CHECK or now < self._next_peer_check:
            return
        self._next_peer_check = now + PEER_CHECK
        topic = self.sub_state.topic_name
        if self._plant_gids and not (self._plant_gids & writer_gids(self, topic)):
            # what the graph held at the decision (a live plant can be taken for gone after
            # a peer was SIGKILLed: CONTRACT.md, "Shared memory, and a SIGKILLed peer")
            # and when DDS received its last state: `silent` is this loop's, which notices
            # late when the loop itself was held (the two differed in race7's failures)
            info = self._last_state_info or {}
            rx = info.get("received_timestamp")
            rx = f"; its last state was received {time.time() - rx * 1e-9:.2f} s ago" if rx else ""
            self.get_logger().warning(f"plant lost: {graph_view(self, topic)}{rx}")
            self.failure = (f"plant lost: the plant of run {self.run_id} left the graph "
                            f"{silent:.1f} s after its last state (tick {self.last_tick}) "
                            "without a final status (its process ended or was killed)")
        elif silent > self.transport["transport.plant_timeout"]:
            self.failure = (f"plant silent: no state of run {self.run_id} for "
                            f"{silent:.1f} s (transport.plant_timeout)")


def main(args=None) -> int:
    exit_now(_main(args))


def _main(args=None) -> int:
    import rclpy
    argv = list(sys.argv if args is None else args)
    stop = StopFlag()
    node = None
    try:
        try:
            init_rclpy(argv)
        except Exception as e:       # rcl could not parse a parameter file or an argument
            return start_error("controller", e)
        try:
            node = ControllerNode()
            check_sections_apply(node, "controller", argv)
        except (ParameterError, cdr.CodecError) as e:
            rclpy.logging.get_logger("controller").fatal(str(e))
            return 2
        loop = node.loop
        # what start-up made is never garbage: out of the collector's way for the run
        gc.collect()
        gc.freeze()
        check = 0.0
        while not node.finished and not stop and not node.failure:
            loop.spin_once(0.05)
            if node.outbox:
                node.flush_outbox()
            if node._first:
                node.repeat_first()
            now = time.monotonic()
            if now >= check:      # not after every tick: its timeouts are seconds
                check = now + CHECK_PERIOD
                node.check_plant(now)
        if node.failure:
            node.get_logger().error(node.failure)
            return 2
        # the last answers reach every reader (a recorder) before the writers go (at most
        # 1 s in all: a dead reader never acknowledges)
        wait_all_acked((node.pub_hip, node.pub_td), 1.0)
        if node.trace is not None:
            node.trace.write()
        return 0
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
    sys.exit(_run("controller"))
