"""A node that watches one simulation: step summaries and the episode status (bringup), and
optionally every state, contact event and refusal (tests, benchmarks).

Given a run_id it keeps only that run's messages (CONTRACT.md, "Run identity"): a latched
status or step summary of another run in the same namespace (an earlier run, a second
simulation) is counted in `foreign` and dropped."""
from __future__ import annotations

import sys
import threading
import time
from typing import Callable, List, Optional

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from tslip_vp_msgs.msg import CommandRefusal, ContactEvent, EpisodeStatus, State, StepSummary

from . import topics as T

# reader side: keep everything the plant's writer delivers
KEEP_ALL = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)
KEEP_ALL_LATCHED = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                              durability=DurabilityPolicy.TRANSIENT_LOCAL)


class EpisodeMonitor(Node):
    def __init__(self, name: str = "monitor", namespace: str = "", streams: bool = False,
                 on_summary: Optional[Callable[[StepSummary], None]] = None, run_id: int = 0,
                 keep: bool = True, **kw):
        """keep=False: the step summaries and statuses are not kept in lists (a long run in
        constant memory; on_summary sees each summary, `status` is the latest status)."""
        super().__init__(name, namespace=namespace or None, **kw)
        self.run_id = run_id           # 0: every run's messages
        self.foreign = 0
        self.keep = keep
        self.summaries: List[StepSummary] = []
        self.statuses: List[EpisodeStatus] = []
        self.status: Optional[EpisodeStatus] = None
        self.running = False                     # a status other than STARTING was seen
        self._bound = False                      # a status naming a bound controller was seen
        self.states: List[State] = []
        self.contacts: List[ContactEvent] = []
        self.refusals: List[CommandRefusal] = []
        self.final: Optional[EpisodeStatus] = None
        self.on_summary = on_summary
        self.cond = threading.Condition()
        self.sub_summary = self.create_subscription(StepSummary, T.STEP_SUMMARY, self._on_summary,
                                                    KEEP_ALL_LATCHED)
        self.sub_status = self.create_subscription(EpisodeStatus, T.EPISODE_STATUS,
                                                   self._on_status, T.STATUS_QOS)
        self.sub_state = self.sub_contact = None
        if streams:
            self.sub_state = self.create_subscription(State, T.STATE, self._store(self.states),
                                                      KEEP_ALL)
            self.sub_contact = self.create_subscription(ContactEvent, T.CONTACT,
                                                        self._store(self.contacts), KEEP_ALL)
            self.create_subscription(CommandRefusal, T.COMMAND_REFUSALS,
                                     self._store(self.refusals), KEEP_ALL)

    def _theirs(self, msg) -> bool:
        if self.run_id and msg.run_id != self.run_id:
            self.foreign += 1
            return True
        return False

    def _store(self, into: list):
        def cb(msg):
            if self._theirs(msg):
                return
            with self.cond:
                into.append(msg)
                self.cond.notify_all()
        return cb

    def _on_summary(self, msg: StepSummary):
        if self._theirs(msg):
            return
        with self.cond:
            if self.keep:
                self.summaries.append(msg)
            self.cond.notify_all()
        if self.on_summary is not None:
            self.on_summary(msg)

    def _on_status(self, msg: EpisodeStatus):
        if self._theirs(msg):
            return
        with self.cond:
            if self.keep:
                self.statuses.append(msg)
            self.status = msg
            self.running = self.running or msg.code != EpisodeStatus.STARTING
            self._bound = self._bound or msg.controller_id != 0
            if msg.final:
                self.final = msg
            self.cond.notify_all()

    def bound(self) -> bool:
        """The plant has bound a controller (its episode has begun)."""
        with self.cond:
            return self._bound

    def plant_matched(self) -> bool:
        """The plant's step_summary and episode_status publishers are discovered."""
        return (self.sub_summary.get_publisher_count() > 0
                and self.sub_status.get_publisher_count() > 0)

    def wait_for(self, pred: Callable[[], bool], timeout: float) -> bool:
        """Wait (for a background executor to deliver) until pred() holds."""
        deadline = time.monotonic() + timeout
        with self.cond:
            while not pred():
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self.cond.wait(min(left, 0.1))
        return True


class BackgroundSpin:
    """Spin nodes of their own rclpy context in a thread (tests, benchmarks).

    Their subscriptions are received as the plant and controller receive theirs (one wait
    set, every ready message taken at once: takeloop.TakeLoop): rclpy's executor wakes
    once per message, and a monitor of a 1 kHz run on a loaded machine fell seconds behind
    the run it watched. Anything else of the nodes (services, events) is served by the
    executor between waits."""

    SERVICE_PERIOD = 0.1     # [s]

    def __init__(self, domain_id: int):
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.executor = SingleThreadedExecutor(context=self.context)
        self._thread = None
        self.nodes = []
        self.error = ""          # the exception that stopped the receiving, if one did

    def add(self, node):
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def start(self):
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()
        return self

    def _spin(self):
        from rclpy.executors import ExternalShutdownException
        try:
            self._receive()
        except ExternalShutdownException:
            pass
        except Exception:
            if self.context.ok():        # not the shutdown of close(): the nodes stop hearing
                import traceback
                self.error = traceback.format_exc()
                sys.stderr.write(f"BackgroundSpin: receiving stopped: {self.error}")

    def _receive(self):
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
        from .takeloop import TakeLoop
        ws, subs, next_service = None, [], 0.0
        while self.context.ok():
            now = time.monotonic()
            if now >= next_service:
                next_service = now + self.SERVICE_PERIOD
                self.executor.spin_once(timeout_sec=0)
            current = [s for n in list(self.nodes) for s in n.subscriptions]
            if current != subs or ws is None:
                subs = current
                ws = _rclpy.WaitSet(len(subs), 0, 0, 0, 0, 0, self.context.handle)
            if not subs:
                time.sleep(0.05)
                continue
            ws.clear_entities()
            for sub in subs:
                ws.add_subscription(sub.handle)
            ws.wait(50_000_000)
            ready = set(ws.get_ready_entities("subscription"))
            for sub in subs:
                if sub.handle.pointer in ready:
                    TakeLoop._drain(sub, lambda msg, info, cb=sub.callback: cb(msg))

    def close(self):
        self.context.try_shutdown()
        if self._thread is not None:
            self._thread.join(5)
        for n in self.nodes:
            try:
                n.destroy_node()
            except Exception:
                pass
        self.executor.shutdown()
