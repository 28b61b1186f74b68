"""The plant node (`ros2 run tslip_vp plant`): the TSLIP plant over DDS.

Wraps tslip_vp.core.engine.Plant, built without a command: at tick 0 it
awaits the controller's touch-down command for step 0. Per tick k it publishes
the contact events of tick k, their step summaries, /clock and the state k,
then integrates k -> k+1 once the commands due for tick k are there (lockstep)
or when the wall clock says so (realtime). The protocol is written down in
msg_defs/tslip_vp_msgs/CONTRACT.md.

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
  transport.executor           events (rclpy's EventsExecutor, default) | single
  transport.run_id             this run's identity in every message (CONTRACT.md, "Run identity");
                               0 (default): a random one

Exit status: 0 completed, 1 fall or damping limit, 2 error (invalid parameter,
command timeout, discovery timeout, interrupted).
"""
from __future__ import annotations

import sys
import time
from typing import Dict, List, Optional

import rclpy
from rcl_interfaces.msg import SetParametersResult
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from tslip_vp_msgs.msg import (CommandRefusal, ContactEvent, EpisodeStatus, HipTorqueCommand, State,
                               StepSummary, TouchdownCommand)

from ..config import PLANT_GROUPS, scenario_from_sections, unflatten
from ..core import layout as L
from ..core.apex import Command
from ..core.engine import CommandRefused, Event, Plant, Scenario
from ..core.params import ParameterError
from . import topics as T
from .takeloop import publish_waiting
from .common import (RCLPY_PARAMETERS, StopFlag, declare_all, describe_error, init_rclpy, locate_parameter_error,
                     make_executor, param_values, plant_defaults, shared_defaults,
                     shutdown_rclpy)
from .convert import (event_to_contact, fill_state, result_to_summary, tick_stamp,
                      touchdown_to_command)

TRANSPORT_DEFAULTS = {
    "transport.mode": "lockstep",
    "transport.command_timeout": 5.0,
    "transport.wait_log": 1.0,
    "transport.hold_timeout": 0.005,
    "transport.discovery_timeout": 30.0,
    "transport.wait_for": [T.STATE, T.CONTACT],
    "transport.executor": "events",
    "transport.run_id": 0,
}
FINAL_CAUSES = {"completed": EpisodeStatus.CAUSE_COMPLETED, "fall": EpisodeStatus.CAUSE_FALL,
                "damping_limit": EpisodeStatus.CAUSE_DAMPING_LIMIT}
# may change while an episode runs; everything else is fixed for the episode
RUNTIME_PARAMETERS = {"transport.command_timeout", "transport.wait_log", "transport.hold_timeout"}


def check_transport(t: Dict[str, object]) -> None:
    """Validate the transport.* values (ParameterError names the parameter)."""
    if t["transport.mode"] not in ("lockstep", "realtime"):
        raise ParameterError(f"parameter 'transport.mode' = {t['transport.mode']!r} "
                             "is not one of ['lockstep', 'realtime']")
    for n in ("transport.command_timeout", "transport.wait_log", "transport.discovery_timeout",
              "transport.hold_timeout"):
        v = t[n]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0 or v != v \
                or v == float("inf"):
            raise ParameterError(f"parameter '{n}' = {v!r} must be a finite number > 0")
    if t["transport.executor"] not in ("events", "single"):
        raise ParameterError(f"parameter 'transport.executor' = {t['transport.executor']!r} "
                             "is not one of ['events', 'single']")
    parse_wait_for(t["transport.wait_for"])
    rid = t["transport.run_id"]
    if isinstance(rid, bool) or not isinstance(rid, int) or rid < 0:
        raise ParameterError(f"parameter 'transport.run_id' = {rid!r} must be an integer >= 0 "
                             "(0: a random one)")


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

        self.pub_clock = self.create_publisher(Clock, T.CLOCK, T.CLOCK_QOS)
        self.pub_state = self.create_publisher(State, T.STATE, T.STREAM_QOS)
        self.pub_contact = self.create_publisher(ContactEvent, T.CONTACT, T.STREAM_QOS)
        self.pub_summary = self.create_publisher(StepSummary, T.STEP_SUMMARY, T.SUMMARY_QOS)
        self.pub_status = self.create_publisher(EpisodeStatus, T.EPISODE_STATUS, T.STATUS_QOS)
        self.pub_refusal = self.create_publisher(CommandRefusal, T.COMMAND_REFUSALS, T.REFUSAL_QOS)
        self.sub_hip = self.create_subscription(HipTorqueCommand, T.HIP_TORQUE, self._on_hip,
                                                T.COMMAND_QOS)
        self.sub_td = self.create_subscription(TouchdownCommand, T.TOUCHDOWN, self._on_touchdown,
                                               T.COMMAND_QOS)
        self._own_pubs = {T.STATE: self.pub_state, T.CONTACT: self.pub_contact,
                          T.STEP_SUMMARY: self.pub_summary, T.EPISODE_STATUS: self.pub_status,
                          T.COMMAND_REFUSALS: self.pub_refusal, T.CLOCK: self.pub_clock}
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
        except (ParameterError, TypeError) as e:
            group = locate_parameter_error(shared, plant, PLANT_GROUPS)
            raise ParameterError(describe_error(e, group)) from None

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
        if not self.started:
            self.mode = self.transport["transport.mode"]
            if sc is not None:
                self.scenario = sc
                self.rate = sc.sim.control_rate
                self._new_episode()
        return SetParametersResult(successful=True)

    # -- episode ------------------------------------------------------------------
    def _warm_up(self):
        """Load the compiled kernel now (a throwaway plant, one tick), not at the first tick."""
        from ..core.engine import Controller
        sc = self.scenario
        p = Plant.from_scenario(sc)
        p.apply_command(Controller(sc.controller, sc.model.d_hip, p.observation()).command)
        p.tick(0.0)
        p.observation()

    def _new_episode(self):
        sc = self.scenario
        # kept across rebuilds before tick 0 (a parameter change does not make a new run)
        self.run_id = self.transport["transport.run_id"] or getattr(self, "run_id", 0) or T.new_id()
        self.plant = Plant.from_scenario(sc)
        self.hip: Dict[int, float] = {}            # tick -> valid torque
        self.td: Dict[int, Command] = {}           # tick -> touch-down command
        self.steps_done = 0
        self.started = False
        self.finished = False
        self.final_status, self.final_reason = "", ""
        self.n_received = self.n_refused = self.n_foreign = 0
        self.n_hip_late = self.n_hip_missing = self.n_td_late = self.n_td_missing = 0
        self.t_start = None
        self._tick_wall = 0.0          # wall time when state k was published
        self._wait_logged = False
        self._held_tau, self._held_tick, self._held_wall = 0.0, -1, 0.0
        self._silent_logged = False
        self._last_cmd: Optional[Command] = None
        self._state_msg = State()
        self._state_msg.run_id = self.run_id
        self._clock_msg = Clock()
        self._pub_wall: Dict[int, float] = {}     # realtime: tick -> wall time state k was sent
        self.latencies: List[float] = []          # realtime: state k sent -> hip torque k received

    def discovery_missing(self) -> List[str]:
        """What is not matched yet: subscribers of the listed topics, the command publishers."""
        missing = []
        for name, n in parse_wait_for(self.transport["transport.wait_for"]):
            if self._own_pubs[name].get_subscription_count() < n:
                missing.append(f"{n} subscriber{'s' if n > 1 else ''} on '{name}'")
        if self.sub_hip.get_publisher_count() < 1:
            missing.append(f"a publisher on '{T.HIP_TORQUE}'")
        if self.sub_td.get_publisher_count() < 1:
            missing.append(f"a publisher on '{T.TOUCHDOWN}'")
        return missing

    def start(self):
        """Tick 0: publish the initial state; the controller answers it."""
        self.started = True
        self.t_start = time.monotonic()
        self.cpu_start = time.process_time()
        self._publish_status("running", "")
        self._publish_tick([])

    def _publish_tick(self, events: List[Event]):
        p, rate = self.plant, self.rate
        apex = False
        for ev in events:
            publish_waiting(self.pub_contact, event_to_contact(ev, rate, self.run_id))
            if ev.step_result is not None:
                publish_waiting(self.pub_summary, result_to_summary(
                    ev.step_result, tick_stamp(_stamp(), ev.tick, rate), self.run_id))
            if ev.type == L.EV_APEX:
                self.steps_done += 1
                apex = True
        tick_stamp(self._clock_msg.clock, p.k, rate)
        publish_waiting(self.pub_clock, self._clock_msg)
        publish_waiting(self.pub_state, fill_state(self._state_msg, p.observation(), p.k, rate))
        self._tick_wall = time.monotonic()
        self._wait_logged = False
        if self.mode == "realtime":
            self._pub_wall[p.k] = self._tick_wall
            self._pub_wall.pop(p.k - 1000, None)
        if p.done:
            self.finish(p.status, p.reason)
        elif self.steps_done >= self.scenario.n_steps:
            self.finish("completed", "")
        elif apex:                     # the latched status stays current: once per step
            self._publish_status("running", "")

    # -- commands -------------------------------------------------------------------
    def _refuse(self, command: int, tick: int, step: int, reason: str):
        self.n_refused += 1
        m = CommandRefusal()
        tick_stamp(m.header.stamp, self.plant.k, self.rate)
        m.run_id = self.run_id
        m.command, m.tick, m.step, m.plant_tick, m.reason = command, tick, step, self.plant.k, reason
        publish_waiting(self.pub_refusal, m)
        self.get_logger().error(f"refused {'hip torque' if command == 0 else 'touch-down'} command "
                                f"for tick {tick}: {reason}")

    def _on_hip(self, msg: HipTorqueCommand):
        if self.finished or not self.started:
            return
        self.n_received += 1
        k, tick, tau = self.plant.k, msg.tick, msg.torque
        if self.mode == "realtime" and tick in self._pub_wall:
            self.latencies.append(time.monotonic() - self._pub_wall[tick])
        try:
            self.plant.validate_torque(tau)
        except CommandRefused as e:
            self._refuse(CommandRefusal.HIP_TORQUE, tick, self.plant.step, str(e))
            return
        if tick < k:
            self.n_hip_late += 1
            if self.mode == "realtime" and tick > self._held_tick:
                self._hold(tau, tick)
            return
        self.hip.setdefault(tick, tau)
        if self.mode == "lockstep" and tick == k:
            self._try_advance()

    def _on_touchdown(self, msg: TouchdownCommand):
        if self.finished or not self.started:
            return
        self.n_received += 1
        p, tick = self.plant, msg.tick
        c = touchdown_to_command(msg)
        if tick < p.k:
            self.n_td_late += 1
            return
        if tick == p.k:
            try:
                if not p.awaiting_command:
                    raise CommandRefused(f"no touch-down command is due (step {p.step})")
                p.validate_command(c)
            except CommandRefused as e:
                self._refuse(CommandRefusal.TOUCHDOWN, tick, c.step, str(e))
                return
        self.td.setdefault(tick, c)
        if self.mode == "lockstep" and tick == p.k:
            self._try_advance()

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
                self._refuse(CommandRefusal.TOUCHDOWN, k, c.step, str(e))
                return False
        elif k in self.td:
            c = self.td.pop(k)
            self._refuse(CommandRefusal.TOUCHDOWN, k, c.step,
                         f"no touch-down command is due (step {p.step})")
        tau = self.hip.get(k)
        if tau is None:
            return False
        events = p.tick(tau)
        self.hip.pop(k, None)
        self.td.pop(k, None)
        self._publish_tick(events)
        return True

    def _hold(self, tau: float, tick: int):
        self._held_tau, self._held_tick, self._held_wall = tau, tick, time.monotonic()
        self._silent_logged = False

    def realtime_tick(self):
        """Realtime: integrate tick k now, with what has arrived (the hold rule)."""
        p = self.plant
        k = p.k
        now = time.monotonic()
        if p.awaiting_command:
            c = self.td.pop(k, None)
            if c is not None:
                try:
                    p.apply_command(c)
                except CommandRefused as e:
                    self._refuse(CommandRefusal.TOUCHDOWN, k, c.step, str(e))
                    c = None
            if c is None:
                if self._last_cmd is None:
                    return False              # step 0: nothing to hold, wait for it
                # late or missing: hold the last command, re-issued for the new step
                self.n_td_missing += 1
                c = Command(p.step, self._last_cmd.theta_td, self._last_cmd.r_vp,
                            self._last_cmd.theta_vp, self._last_cmd.vp_frame)
                p.apply_command(c)
            self._last_cmd = c
        tau = self.hip.pop(k, None)
        if tau is not None:
            self._hold(tau, k)
        else:
            # the hold rule: the newest valid torque (by tick), while it is at most
            # transport.hold_timeout old in simulation time; zero torque after that
            self.n_hip_missing += 1
            age = (k - self._held_tick) / self.rate
            tau = self._held_tau if (self._held_tick >= 0
                                     and age <= self.transport["transport.hold_timeout"]) else 0.0
            silent = now - max(self._held_wall, self.t_start)
            if silent > self.transport["transport.command_timeout"] and not self._silent_logged:
                self._silent_logged = True
                self.get_logger().warning(f"no hip torque command for {silent:.1f} s "
                                          f"(transport.command_timeout): zero hip torque")
                self._publish_status("waiting", "no hip torque command: zero hip torque")
        for old in [t for t in self.hip if t < k]:
            del self.hip[old]
        for old in [t for t in self.td if t <= k]:
            del self.td[old]
        events = p.tick(tau)
        self._publish_tick(events)
        return True

    # -- waiting and the end --------------------------------------------------------
    def waiting_for(self) -> str:
        p, k = self.plant, self.plant.k
        what = []
        if k not in self.hip:
            what.append(f"the hip torque command for tick {k}")
        if p.awaiting_command and k not in self.td:
            what.append(f"the touch-down command for step {p.step} (tick {k})")
        return " and ".join(what) or f"the commands for tick {k}"

    def check_wait(self, now: float):
        """Lockstep: log a long wait, end the episode after transport.command_timeout."""
        if self.finished or not self.started:
            return
        waited = now - self._tick_wall
        timeout = self.transport["transport.command_timeout"]
        if waited > timeout:
            self.finish("error", f"no valid command within transport.command_timeout = {timeout} s: "
                                 f"waited for {self.waiting_for()}")
        elif waited > self.transport["transport.wait_log"] and not self._wait_logged:
            self._wait_logged = True
            self.get_logger().warning(f"waiting for {self.waiting_for()} ({waited:.1f} s, "
                                      f"timeout {timeout} s)")
            self._publish_status("waiting", f"waiting for {self.waiting_for()}")

    def finish(self, status: str, reason: str):
        if self.finished:
            return
        self.finished = True
        self.final_status, self.final_reason = status, reason
        self._publish_status(status, reason, final=True)
        p = self.plant
        wall = time.monotonic() - self.t_start if self.t_start is not None else 0.0
        self.cpu_time = time.process_time() - self.cpu_start if self.t_start is not None else 0.0
        text = (f"plant: {status}{': ' + reason if reason else ''} after {self.steps_done} steps, "
                f"{p.k} ticks, {float(p.S[L.T]):.3f} s simulated, {wall:.2f} s wall, "
                f"{self.cpu_time:.2f} s cpu ({self.mode}"
                f"{', %.0f ticks/s' % (p.k / wall) if wall > 0 else ''}); commands: "
                f"{self.n_received} received, {self.n_refused} refused, {self.n_foreign} foreign; "
                f"hip torques: {self.n_hip_late} late, {self.n_hip_missing} missing; touch-downs: "
                f"{self.n_td_late} too late, {self.n_td_missing} missing{self._latency_text()}")
        (self.get_logger().info if status == "completed" else self.get_logger().error)(text)

    def _latency_text(self) -> str:
        if not self.latencies:
            return ""
        lat = sorted(self.latencies)
        q = lambda f: 1e3 * lat[min(len(lat) - 1, int(f * len(lat)))]
        return (f"; state -> hip torque latency p50 {q(0.5):.2f} ms, p95 {q(0.95):.2f} ms, "
                f"max {1e3 * lat[-1]:.2f} ms (period {1e3 / self.rate:.2f} ms)")

    def _publish_status(self, status: str, reason: str, final: bool = False):
        m = EpisodeStatus()
        tick_stamp(m.header.stamp, self.plant.k, self.rate)
        m.contract_version, m.run_id = EpisodeStatus.CONTRACT_VERSION, self.run_id
        m.code = T.STATUS_CODES[status]
        m.status, m.reason, m.final, m.mode = status, reason, final, self.mode
        if final:
            m.cause = FINAL_CAUSES.get(status, EpisodeStatus.CAUSE_ERROR)
        m.steps, m.ticks, m.sim_time = self.steps_done, self.plant.k, float(self.plant.S[L.T])
        m.wall_time = time.monotonic() - self.t_start if self.t_start is not None else 0.0
        m.commands_received, m.commands_refused = self.n_received, self.n_refused
        m.commands_foreign = self.n_foreign
        m.hip_torques_late, m.hip_torques_missing = self.n_hip_late, self.n_hip_missing
        m.touchdowns_too_late, m.touchdowns_missing = self.n_td_late, self.n_td_missing
        self.pub_status.publish(m)

    def flush(self, timeout: float = 5.0):
        """Wait until the last messages are acknowledged by every reader.

        Fast DDS resends a sample lost in transport only on the writer's periodic
        heartbeat (3 s by default): the wait must outlast it, or a reader can be left
        without the last states when this process exits."""
        for pub in (self.pub_status, self.pub_summary, self.pub_state, self.pub_contact,
                    self.pub_clock):
            try:
                pub.wait_for_all_acked(Duration(seconds=timeout))
            except Exception:
                pass


def _stamp():
    from builtin_interfaces.msg import Time
    return Time()


def run(node: PlantNode, executor, stop: StopFlag) -> int:
    log = node.get_logger()
    t0 = time.monotonic()
    dt = node.transport["transport.discovery_timeout"]
    while not stop:
        missing = node.discovery_missing()
        if not missing:
            break
        if time.monotonic() - t0 > dt:
            node.finish("error", f"discovery timeout after {dt} s: no {', no '.join(missing)}")
            return 2
        executor.spin_once(timeout_sec=0.05)
    if stop:
        node.finish("error", f"interrupted by {stop.name} before tick 0")
        return 2
    log.info(f"discovered the controller after {time.monotonic() - t0:.2f} s; "
             f"running {node.scenario.n_steps} steps ({node.mode})")
    node.start()
    if node.mode == "lockstep":
        while not node.finished and not stop:
            executor.spin_once(timeout_sec=0.05)
            node.check_wait(time.monotonic())
    else:
        period = 1.0 / node.rate
        # the wall clock starts once the controller has answered tick 0 (touch-down command
        # for step 0 and hip torque): its start-up is not counted as late commands
        while not node.finished and not stop and not (0 in node.td and 0 in node.hip):
            executor.spin_once(timeout_sec=0.05)
            node.check_wait(time.monotonic())
        deadline = time.monotonic()
        while not node.finished and not stop:
            now = time.monotonic()
            if now >= deadline:
                node.realtime_tick()
                deadline += period
            else:
                executor.spin_once(timeout_sec=deadline - now)
    if stop and not node.finished:
        node.finish("error", f"interrupted by {stop.name}")
    return T.EXIT_CODES[node.final_status]


def main(args=None) -> int:
    stop = StopFlag()
    init_rclpy(args if args is not None else sys.argv)
    node = executor = None
    try:
        try:
            node = PlantNode()
            executor = make_executor(node.transport["transport.executor"])
        except ParameterError as e:
            rclpy.logging.get_logger("plant").fatal(str(e))
            return 2
        executor.add_node(node)
        code = run(node, executor, stop)
        node.flush()
        return code
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        shutdown_rclpy()


if __name__ == "__main__":
    sys.exit(main())
