"""Player node: publish a bag's messages onto their topics again.

    ros2 run tslip_vp player --ros-args -p bag:=runs/sim1            # original timing
    ros2 run tslip_vp player --ros-args -p bag:=runs/sim1 -p rate:=0.5 -p publish_clock:=true
    ros2 run tslip_vp player --ros-args -p bag:=runs/sim1 -p fast:=true -p wait_for_subscribers:=1

Messages go out in log-time order, as the serialized CDR stored in the bag.
- Timed (default): the gaps between log times are kept, divided by `rate`.
- `fast`: as fast as the subscribers take them. Publishers are RELIABLE +
  KEEP_ALL, so DDS flow control paces the player by its slowest subscriber.
  Before the first message the player waits until every topic has
  `wait_for_subscribers` matched subscribers (at most `wait_timeout` seconds),
  and before it exits until every subscriber has acknowledged every message.
- `publish_clock`: publish rosgraph_msgs/Clock on `clock_topic` (default /clock)
  at each new log time, and skip the bag's own clock topics.
- `topics`: play only these (fully qualified names); `remap`: "from_prefix:to_prefix"
  entries that move topics, e.g. "/sim1:/replay".
Durability follows what the bag recorded as offered (transient_local stays so).
"""
from __future__ import annotations

import sys
import time

from .recorder_node import RecorderError, import_type

CLOCK_TYPE = "rosgraph_msgs/msg/Clock"


class PlayerError(Exception):
    pass


def _remap(topic: str, rules) -> str:
    for src, dst in rules:
        if topic == src or topic.startswith(src.rstrip("/") + "/"):
            return dst.rstrip("/") + topic[len(src.rstrip("/")):]
    return topic


def publish(pub, msg, stop=lambda: False, timeout: float = 60.0):
    from .takeloop import publish_waiting
    try:
        publish_waiting(pub, msg, stop, timeout)
    except TimeoutError as e:
        raise PlayerError(str(e)) from None


class Player:
    def __init__(self, node, bag, topics=(), remap=(), publish_clock=False,
                 clock_topic="/clock"):
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
        self.node, self.bag = node, bag
        self.publish_clock = publish_clock
        rules = []
        for r in remap:
            src, sep, dst = r.partition(":")
            if not sep or not src.startswith("/") or not dst.startswith("/"):
                raise PlayerError(f"remap rule '{r}' is not 'from_prefix:to_prefix' "
                                  "(both fully qualified)")
            rules.append((src, dst))
        wanted = set(topics)
        unknown = wanted - set(bag.topics)
        if unknown:
            raise PlayerError(f"the bag has no topic {', '.join(sorted(unknown))} "
                              f"(it has {', '.join(sorted(bag.topics))})")
        self.publishers = {}   # bag topic -> publisher
        for name, t in bag.topics.items():
            if wanted and name not in wanted:
                continue
            if publish_clock and t.type == CLOCK_TYPE:
                continue  # replaced by the player's own clock
            try:
                msg_type = import_type(t.type)
            except RecorderError as e:
                raise PlayerError(f"cannot play {name}: {e}") from None
            latched = any(q.get("durability") == "transient_local" for q in t.qos)
            qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, depth=1,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=(DurabilityPolicy.TRANSIENT_LOCAL if latched
                                         else DurabilityPolicy.VOLATILE))
            self.publishers[name] = node.create_publisher(msg_type, _remap(name, rules), qos)
        self.clock_pub = None
        if publish_clock:
            from rosgraph_msgs.msg import Clock
            self._clock_msg = Clock()
            self.clock_pub = node.create_publisher(Clock, clock_topic, QoSProfile(
                history=HistoryPolicy.KEEP_ALL, depth=1, reliability=ReliabilityPolicy.RELIABLE))
        self.count = 0

    def _all_publishers(self):
        return list(self.publishers.values()) + ([self.clock_pub] if self.clock_pub else [])

    def wait_for_subscribers(self, n: int, timeout: float, stop) -> None:
        if n <= 0:
            return
        deadline = time.monotonic() + timeout
        while True:
            missing = [p.topic_name for p in self.publishers.values()
                       if p.get_subscription_count() < n]
            if not missing:
                return
            if stop():
                raise PlayerError("interrupted while waiting for subscribers")
            if time.monotonic() > deadline:
                want = "no matched subscriber" if n == 1 else f"fewer than {n} matched subscribers"
                topics = missing[0] if len(missing) == 1 else \
                    ", ".join(missing[:-1]) + " and " + missing[-1]
                raise PlayerError(f"after {timeout:g} s, {topics} "
                                  f"{'has' if len(missing) == 1 else 'have'} {want}")
            time.sleep(0.01)

    def play(self, rate: float = 1.0, fast: bool = False, stop=lambda: False) -> int:
        if not fast and not rate > 0:
            raise PlayerError(f"rate must be positive (got {rate}); use fast:=true for "
                              "as fast as possible")
        start_wall = start_log = None
        last_clock = None
        for topic, _, log_time, data in self.bag.messages(list(self.publishers)):
            if stop():
                break
            if not fast:
                if start_wall is None:
                    start_wall, start_log = time.monotonic(), log_time
                due = start_wall + (log_time - start_log) / 1e9 / rate
                while True:
                    wait = due - time.monotonic()
                    if wait <= 0 or stop():
                        break
                    time.sleep(min(wait, 0.05))
            if self.clock_pub is not None and (last_clock is None or log_time > last_clock):
                last_clock = log_time
                self._clock_msg.clock.sec, self._clock_msg.clock.nanosec = divmod(
                    log_time, 1_000_000_000)
                publish(self.clock_pub, self._clock_msg, stop)
            publish(self.publishers[topic], bytes(data), stop)
            self.count += 1
        return self.count

    def wait_acked(self, timeout: float) -> bool:
        from rclpy.duration import Duration
        ok = True
        for p in self._all_publishers():
            ok = p.wait_for_all_acked(Duration(nanoseconds=int(timeout * 1e9))) and ok
        return ok


def main(args=None) -> int:
    import rclpy
    from ..bag import BagError, open_bag
    from ..core.params import ParameterError
    from ..parameters import PLAYER

    from .common import StopFlag, declare_table, init_rclpy, shutdown_rclpy
    init_rclpy(args)
    stop = StopFlag()          # SIGINT/SIGTERM: finish cleanly (close the bag, ack)
    node = rclpy.create_node("player")
    stopped = lambda: bool(stop) or not rclpy.ok()  # noqa: E731
    try:
        p = declare_table(node, PLAYER).__getitem__
        if not p("bag"):
            raise PlayerError("no bag given (-p bag:=PATH)")
        bag = open_bag(p("bag"))
        if bag.recovered:
            node.get_logger().warning(bag.report)
        player = Player(node, bag, [t for t in p("topics") if t], [r for r in p("remap") if r],
                        p("publish_clock"), p("clock_topic"))
        player.wait_for_subscribers(p("wait_for_subscribers"), p("wait_timeout"), stopped)
        t0 = time.monotonic()
        n = player.play(p("rate"), p("fast"), stopped)
        acked = player.wait_acked(p("wait_timeout"))
        print(f"player: published {n} messages from {bag.path} in {time.monotonic() - t0:.2f} s"
              + ("" if acked else " (not every subscriber acknowledged them all)")
              + (" (interrupted)" if stop else ""), flush=True)
        return 0
    except (BagError, PlayerError, ParameterError) as e:
        print(f"player: {e}", file=sys.stderr, flush=True)
        return 2
    finally:
        node.destroy_node()
        shutdown_rclpy()


if __name__ == "__main__":
    from .entry import run as _run
    sys.exit(_run("player"))
