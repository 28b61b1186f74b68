"""Markers node: the robot as visualization_msgs/MarkerArray, for RViz and Foxglove.

    ros2 run tslip_vp markers --ros-args -r __ns:=/sim1 --params-file config/default.yaml

Subscribes `state` and `touchdown` (the commands in force, for the virtual
point) and publishes `markers` at `rate` Hz of simulation time (default 30),
not every control tick: the state whose stamp first reaches each display
instant k / rate is drawn, so the output depends only on the states, not on
timing. Markers (frame `world`, the sagittal plane is the world x-y plane with
y up, z = 0; view it along -z):

  trunk (hip -> head), com, leg (hip -> foot; green in stance, grey in flight),
  foot, grf (arrow from the foot, `grf_scale` metres per body weight; stance
  only), vp and vp_line (the virtual point and the foot -> VP line the GRF is
  aligned with; stance only), ground (the ground under the robot), label.

Parameters: rate, grf_scale, head (trunk top above the CoM [m]), model.m and
model.g (body weight; a scenario file's `/**` section sets them),
stop_when_publishers_gone (exit once the state publisher has left; default true),
wait_for_subscribers (take no state before `markers` has that many subscribers, e.g.
1 for a recorder; default 0) and wait_timeout; transport.run_id: draw only that run's
states and commands (by their run_id; bringup sets it), 0 (default): the run of the
first state taken.
It takes states with the recorder's fast receive loop and deserializes only the
ones it draws, so it keeps up with the lockstep loop.
"""
from __future__ import annotations

import collections
import math
import sys
import time

from .takeloop import publish_waiting, wait_all_acked

FRAME_ID = "world"
NAMESPACES = ("trunk", "com", "leg", "foot", "grf", "vp", "vp_line", "ground", "label")

# colours (r, g, b, a)
C_TRUNK = (0.12, 0.30, 0.70, 1.0)
C_COM = (0.05, 0.05, 0.05, 1.0)
C_STANCE = (0.10, 0.55, 0.20, 1.0)
C_FLIGHT = (0.55, 0.55, 0.55, 1.0)
C_FOOT = (0.20, 0.20, 0.20, 1.0)
C_GRF = (0.85, 0.15, 0.10, 1.0)
C_VP = (0.95, 0.60, 0.05, 1.0)
C_GROUND = (0.35, 0.25, 0.15, 1.0)


def hip_point(state):
    """Hip from the foot and the leg (CONVENTIONS.md: foot = H + l (cos thL, -sin thL))."""
    return (state.foot_x - state.leg_length * math.cos(state.leg_angle),
            state.foot_y + state.leg_length * math.sin(state.leg_angle))


def vp_point(state, r_vp, theta_vp, vp_frame):
    """The virtual point: body frame (VP_A, frame 0) or world frame (VP_B, frame 1)."""
    a = (state.theta + theta_vp) if vp_frame == 0 else (math.pi / 2 + theta_vp)
    return state.x + r_vp * math.cos(a), state.y + r_vp * math.sin(a)


def build_markers(state, command=None, body_weight=80.0 * 9.81, grf_scale=0.25, head=0.4):
    """The MarkerArray for one State (command: TouchdownCommand in force, or None)."""
    from geometry_msgs.msg import Point
    from visualization_msgs.msg import Marker, MarkerArray

    stamp = state.header.stamp
    out = MarkerArray()

    def marker(ns, kind, color, scale=(0.05, 0.05, 0.05)):
        m = Marker()
        m.header.frame_id = FRAME_ID
        m.header.stamp = stamp
        m.ns, m.id, m.type, m.action = ns, NAMESPACES.index(ns), kind, Marker.ADD
        m.pose.orientation.w = 1.0
        m.scale.x, m.scale.y, m.scale.z = scale
        m.color.r, m.color.g, m.color.b, m.color.a = color
        out.markers.append(m)
        return m

    def delete(ns):
        m = Marker()
        m.header.frame_id = FRAME_ID
        m.header.stamp = stamp
        m.ns, m.id, m.action = ns, NAMESPACES.index(ns), Marker.DELETE
        out.markers.append(m)

    def pt(x, y):
        return Point(x=float(x), y=float(y), z=0.0)

    hip = hip_point(state)
    top = (state.x + head * math.cos(state.theta), state.y + head * math.sin(state.theta))
    stance = state.phase == 1
    marker("trunk", Marker.LINE_STRIP, C_TRUNK, (0.06, 0.0, 0.0)).points = [pt(*hip), pt(*top)]
    m = marker("com", Marker.SPHERE, C_COM, (0.09, 0.09, 0.09))
    m.pose.position = pt(state.x, state.y)
    marker("leg", Marker.LINE_STRIP, C_STANCE if stance else C_FLIGHT,
           (0.03, 0.0, 0.0)).points = [pt(*hip), pt(state.foot_x, state.foot_y)]
    m = marker("foot", Marker.SPHERE, C_FOOT, (0.05, 0.05, 0.05))
    m.pose.position = pt(state.foot_x, state.foot_y)
    if stance:
        tip = (state.foot_x + grf_scale * state.grf_x / body_weight,
               state.foot_y + grf_scale * state.grf_y / body_weight)
        marker("grf", Marker.ARROW, C_GRF, (0.025, 0.05, 0.08)).points = [
            pt(state.foot_x, state.foot_y), pt(*tip)]
    else:
        delete("grf")
    if stance and command is not None:
        v = vp_point(state, command.r_vp, command.theta_vp, command.vp_frame)
        m = marker("vp", Marker.SPHERE, C_VP, (0.07, 0.07, 0.07))
        m.pose.position = pt(*v)
        marker("vp_line", Marker.LINE_STRIP, C_VP[:3] + (0.6,), (0.01, 0.0, 0.0)).points = [
            pt(state.foot_x, state.foot_y), pt(*v)]
    else:
        delete("vp")
        delete("vp_line")
    marker("ground", Marker.LINE_STRIP, C_GROUND, (0.02, 0.0, 0.0)).points = [
        pt(state.x - 3.0, state.ground_height), pt(state.x + 3.0, state.ground_height)]
    m = marker("label", Marker.TEXT_VIEW_FACING, C_COM, (0.0, 0.0, 0.12))
    m.pose.position = pt(state.x, state.y + head + 0.25)
    t = stamp.sec + stamp.nanosec * 1e-9
    m.text = f"step {state.step}  t = {t:.2f} s  {'stance' if stance else 'flight'}"
    return out


class DisplayClock:
    """Which stamps to draw: the first one at or after each instant k / rate."""

    def __init__(self, rate: float):
        if not rate > 0:
            raise ValueError(f"rate must be positive, got {rate}")
        self.period_ns = int(round(1e9 / rate))
        self.next_ns = None

    def due(self, stamp_ns: int) -> bool:
        if self.next_ns is not None and stamp_ns < self.next_ns:
            if stamp_ns + self.period_ns < self.next_ns:   # time went back: a new run
                self.next_ns = None
            else:
                return False
        self.next_ns = (stamp_ns // self.period_ns + 1) * self.period_ns
        return True


class MarkersNode:
    def __init__(self, node, rate=30.0, body_weight=80.0 * 9.81, grf_scale=0.25, head=0.4,
                 hold=2.0, run_id=0):
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        from tslip_vp_msgs.msg import State, TouchdownCommand
        from visualization_msgs.msg import MarkerArray
        from .recorder_node import run_id_reader, stamp_reader
        from .takeloop import TakeLoop
        self.node = node
        self.State = State
        self.clock = DisplayClock(rate)
        self.body_weight, self.grf_scale, self.head = body_weight, grf_scale, head
        self.commands = {}          # step -> TouchdownCommand
        self.published = 0
        self.received = 0          # states taken
        self.loop = TakeLoop(node)
        keep_all = QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=1,
                              reliability=ReliabilityPolicy.RELIABLE,
                              durability=DurabilityPolicy.VOLATILE)
        # KEEP_LAST, deep (about a minute at 30 Hz): a recorder that stops taking (or
        # dies) cannot stall this node; one that keeps up with the plant loses nothing
        self.pub = node.create_publisher(MarkerArray, "markers", QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=2000, reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.VOLATILE))
        self._stamp = stamp_reader(State)
        self._queue = collections.deque()   # due states waiting for their step's command
        self.hold_ns = int(hold * 1e9)
        # commands first: the loop drains its subscriptions in this order
        self.cmd_sub = self.loop.subscribe(TouchdownCommand, "touchdown", keep_all,
                                           self._on_command, raw=False)
        self.state_sub = self.loop.subscribe(State, "state", keep_all, self._on_state, raw=True)
        # one run: given, or that of the first state taken (by the messages' run_id; not a
        # DDS content filter: see recorder_node, "One run")
        self.run_id = int(run_id)
        # unbound: commands by run until the first state says which run is drawn
        self._unbound = None if self.run_id else {}
        self._run_of = run_id_reader(State)
        self.n_foreign = 0

    def _on_command(self, msg, info):
        if msg.run_id != self.run_id:
            if self._unbound is not None and msg.run_id:   # before the first state of a run
                self._unbound.setdefault(msg.run_id, {})[msg.step] = msg
            else:
                self.n_foreign += 1           # another run's
            return
        self.commands[msg.step] = msg
        self._draw_queued()

    def command_for(self, step):
        if step in self.commands:
            return self.commands[step]
        earlier = [s for s in self.commands if s < step]
        return self.commands[max(earlier)] if earlier else None

    def _on_state(self, data, info):
        from rclpy.serialization import deserialize_message
        run_id = self._run_of(data)
        if run_id != self.run_id:
            if self.run_id:                   # another run's
                self.n_foreign += 1
                return
            self.run_id = run_id              # the first state's run
            self.commands = self._unbound.pop(run_id, {})
            self.n_foreign += sum(map(len, self._unbound.values()))
            self._unbound = None
        self.received += 1
        stamp = self._stamp(data)
        if stamp is None or not self.clock.due(stamp):
            return
        self._queue.append((stamp, deserialize_message(bytes(data), self.State)))
        self._draw_queued()

    def _draw_queued(self, force=False):
        """Draw due states in order. A stance state waits for its step's touch-down command
        (DDS orders nothing across topics) at most hold s of simulation time; then it is
        drawn with the latest command."""
        while self._queue:
            stamp, state = self._queue[0]
            # (also before any command came: the first may still be on its way)
            waiting = (state.phase == 1 and state.step not in self.commands
                       and self._queue[-1][0] - stamp < self.hold_ns)
            if waiting and not force:
                return
            self._queue.popleft()
            publish_waiting(self.pub, build_markers(state, self.command_for(state.step),
                                                    self.body_weight, self.grf_scale, self.head))
            self.published += 1

    def run(self, stop, stop_when_publishers_gone=True, wait_for_subscribers=0,
            wait_timeout=30.0):
        """Draw until a signal (or the state publisher left). With wait_for_subscribers, no
        state is taken before `markers` has that many matched subscribers (a recorder):
        the states wait in the reader, so no marker array is published unheard."""
        deadline = time.monotonic() + wait_timeout
        while self.pub.get_subscription_count() < wait_for_subscribers:
            if stop() or time.monotonic() > deadline:
                self.node.get_logger().warning(
                    f"markers has {self.pub.get_subscription_count()} of "
                    f"{wait_for_subscribers} subscribers after {wait_timeout:g} s; drawing anyway")
                break
            time.sleep(0.01)
        seen = False
        last_graph = time.monotonic()
        while not stop():
            self.loop.spin_once(0.05)
            now = time.monotonic()
            if stop_when_publishers_gone and now - last_graph >= 0.2:
                last_graph = now
                # matched (data never overtakes it) or in the graph (which may lag the data)
                n = max(self.state_sub.get_publisher_count(),
                        self.node.count_publishers(self.state_sub.topic_name))
                if n:
                    seen = True
                elif seen or self.received:   # a state taken: its publisher was there
                    self.loop.take_all()
                    self._draw_queued(force=True)
                    return "the state publisher left"
        self.loop.take_all()
        self._draw_queued(force=True)
        return "signal"


def main(args=None) -> int:
    import rclpy

    from ..core.params import ParameterError
    from ..parameters import MARKERS
    from .common import StopFlag, declare_table, init_rclpy, shutdown_rclpy
    init_rclpy(args)
    stop = StopFlag()          # SIGINT/SIGTERM: finish cleanly (close the bag, ack)
    node = rclpy.create_node("markers")
    try:
        try:
            p = declare_table(node, MARKERS).__getitem__
        except ParameterError as e:
            print(f"markers: {e}", file=sys.stderr)
            return 2
        if not p("rate") > 0 or not p("model.m") > 0 or not p("model.g") > 0:
            print("markers: rate, model.m and model.g must be positive", file=sys.stderr)
            return 2
        if not isinstance(p("transport.run_id"), int) or p("transport.run_id") < 0:
            print("markers: transport.run_id must be an integer >= 0", file=sys.stderr)
            return 2
        m = MarkersNode(node, p("rate"), p("model.m") * p("model.g"), p("grf_scale"), p("head"),
                        run_id=p("transport.run_id"))
        why = m.run(lambda: bool(stop) or not rclpy.ok(), p("stop_when_publishers_gone"),
                    p("wait_for_subscribers"), p("wait_timeout"))
        # the last arrays reach the recorder before the writer goes, at most 1 s (as the
        # plant and the controller: a dead reader never acknowledges, and every node exits
        # within 2 s of the end of its episode whoever has died)
        wait_all_acked((m.pub,), 1.0)
        print(f"markers: published {m.published} marker arrays of run {m.run_id} ({why})"
              + (f"; {m.n_foreign} messages of other runs ignored" if m.n_foreign else ""),
              flush=True)
        return 0
    finally:
        node.destroy_node()
        shutdown_rclpy()


if __name__ == "__main__":
    from .entry import run as _run
    sys.exit(_run("markers"))
