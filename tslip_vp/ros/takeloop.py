"""A fast receive loop for nodes that must keep up with every control tick.

rclpy's executors wake once per message and rebuild their wait set each time:
measured here about 2,400 messages per second for one subscription, slower than
the lockstep loop publishes (state + hip torque + clock at ~2,000 ticks/s).
This loop waits on all subscriptions at once and, when one is ready, takes
every message it holds before waiting again: over 30,000 messages per second.

Handlers get (data, info): data is the message (bytes for raw subscriptions),
info rmw's message info dict (source_timestamp, received_timestamp, ...).
The node's services (parameters, type description) are served between waits, at
most every `service_period` seconds (serve()), and so are the loop's unwaited
subscriptions (subscribe(wait=False)).
"""
from __future__ import annotations

import time
from typing import Callable, Dict, Optional

from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy


class TakeLoop:
    def __init__(self, node, service_period: float = 0.1, per_sub: Optional[int] = None):
        """per_sub: take at most this many messages of one subscription before the next
        one's turn (in rounds until all are empty): a stream that arrives as fast as it is
        taken, a flood, cannot keep the others' messages waiting. None: each one emptied."""
        self.node = node
        self._per_sub = per_sub
        # Subscription -> what a wait and a take need, looked up once (not per message):
        # (handle, handle pointer, take_message, msg_type, raw, handler(data, info))
        self._subs: Dict[object, tuple] = {}
        self._unwaited: Dict[object, tuple] = {}    # subscribe(wait=False): taken by serve()
        self._waitset = None
        self._entries: list = []
        self._handles: list = []           # the wait set's subscriptions, in entry order
        self._by_pointer: dict = {}        # handle pointer -> entry
        self._executor = SingleThreadedExecutor(context=node.context)
        self._executor.add_node(node)
        self._service_period = service_period
        self._next_service = 0.0

    def subscribe(self, msg_type, topic: str, qos, handler: Callable, raw: bool = True,
                  wait: bool = True):
        """A subscription whose every message goes to handler(data, info).

        wait False: not in the wait set, its messages taken by serve() (every
        service_period) and by take()/take_all(): for rare messages that need no answer
        within the tick (statuses). Each subscription in the wait set costs every wait: about
        1 us of a lockstep tick, in each node (rcl_wait attaches and detaches it)."""
        sub = self.node.create_subscription(msg_type, topic, handler, qos, raw=raw)
        h = sub.handle
        self._subs[sub] = (h, h.pointer, h.take_message, sub.msg_type, sub.raw, handler)
        if not wait:
            self._unwaited[sub] = self._subs[sub]
        self._waitset = None
        return sub

    def unsubscribe(self, sub):
        self._subs.pop(sub, None)
        self._unwaited.pop(sub, None)
        self.node.destroy_subscription(sub)
        self._waitset = None

    def take(self, sub) -> int:
        """Take and handle what one subscription holds (at most per_sub), without waiting."""
        return self._take(self._subs[sub], self._per_sub)

    def take_all(self) -> int:
        """Take and handle every message already received (at most per_sub of each), without
        waiting."""
        n = 0
        for entry in list(self._subs.values()):
            n += self._take(entry, self._per_sub)
        return n

    def serve(self):
        """Serve the node's services and parameters, and take what the loop's unwaited
        subscriptions hold, if service_period has passed.

        Each service's waiting requests are taken and answered here, and a subscription
        outside this loop (rclpy's TimeSource on /clock, with use_sim_time) gets what it
        holds: a take that finds nothing costs microseconds. The executor's spin_once(0)
        rebuilds a wait set of every entity of the node and waits on it: 0.5-0.9 ms per
        call measured in the plant and controller, which made a 1 kHz realtime tick late
        ten times a second. A node with timers, clients or guard conditions (none of
        tslip_vp's) is served by the executor as before."""
        now = time.monotonic()
        if now < self._next_service:
            return
        self._next_service = now + self._service_period
        for entry in list(self._unwaited.values()):
            self._take(entry, self._per_sub)
        node = self.node
        if any(True for _ in node.timers) or any(True for _ in node.clients) or \
                any(True for _ in node.guards):
            self._executor.spin_once(timeout_sec=0)
            return
        for srv in list(node.services):
            while True:
                with srv.handle:
                    request, header = srv.handle.service_take_request(srv.srv_type.Request) \
                        or (None, None)
                if header is None:
                    break
                srv.send_response(srv.callback(request, srv.srv_type.Response()), header)
        for sub in list(node.subscriptions):
            if sub not in self._subs:
                self._drain(sub, lambda msg, info, cb=sub.callback: cb(msg))

    def spin_once(self, timeout_s: float, budget_s: Optional[float] = None) -> int:
        """Wait up to timeout_s for messages; handle all that are ready (for at most budget_s
        seconds, if given: a stream that arrives as fast as it is taken would otherwise keep
        the caller from its other duties). Returns their count."""
        if time.monotonic() >= self._next_service:
            self.serve()
        ws = self._waitset
        if ws is None:
            if len(self._subs) == len(self._unwaited):
                time.sleep(timeout_s)
                return 0
            ws = self._build_waitset()
        # rcl_wait leaves only the ready entities in the set: it is refilled for every wait
        ws.clear_entities()
        add = ws.add_subscription
        for h in self._handles:
            add(h)
        ws.wait(int(timeout_s * 1e9))
        ready = ws.get_ready_entities("subscription")
        if len(ready) == 1 and budget_s is None:      # the lockstep case: one topic ready
            e = self._by_pointer.get(ready[0])
            return 0 if e is None else self._take(e, self._per_sub)
        todo = [e for e in self._entries if e[1] in ready]
        if budget_s is None and self._per_sub is None:
            return sum(self._take(e, None) for e in todo)
        # rounds of at most per_sub (64) messages per subscription: none waits behind a busy one
        per = self._per_sub or 64
        until = None if budget_s is None else time.monotonic() + budget_s
        n = 0
        while todo:
            still = []
            for e in todo:
                k = self._take(e, per)
                n += k
                if k == per:
                    still.append(e)
            todo = still
            if until is not None and time.monotonic() >= until:
                break
        return n

    def _build_waitset(self):
        self._entries = [e for sub, e in self._subs.items() if sub not in self._unwaited]
        self._handles = [e[0] for e in self._entries]
        self._by_pointer = {e[1]: e for e in self._entries}
        self._waitset = _rclpy.WaitSet(len(self._entries), 0, 0, 0, 0, 0,
                                       self.node.context.handle)
        return self._waitset

    @staticmethod
    def _take(entry, limit: Optional[int]) -> int:
        # without `with handle`: the subscriptions of a loop are taken and destroyed by the
        # thread that runs it (unsubscribe, destroy), never while a take is under way, and
        # the context manager costs about as much as the take itself (~3 us)
        _, _, take, msg_type, raw, handler = entry
        n = 0
        while limit is None or n < limit:
            got = take(msg_type, raw)
            if got is None:
                return n
            handler(got[0], got[1])
            n += 1
        return n

    @staticmethod
    def _drain(sub, handler, limit: Optional[int] = None) -> int:
        """Take and handle what a subscription outside the loop holds (its handle held in
        use meanwhile: another thread may own it)."""
        with sub.handle:
            return TakeLoop._take((None, None, sub.handle.take_message, sub.msg_type, sub.raw,
                                   handler), limit)

    def destroy(self):
        self._executor.remove_node(self.node)
        self._executor.shutdown(timeout_sec=0)


def publish_waiting(pub, msg, stop=lambda: False, timeout: float = 60.0):
    """publish(), waiting while a KEEP_ALL writer is full.

    A KEEP_ALL writer keeps every sample until each reliable reader acknowledges it; when
    its history is full (Fast DDS: 5000 samples) publish() blocks 100 ms and then fails.
    Then wait for acknowledgements and try again, so the slowest subscriber sets the pace
    (raises TimeoutError after `timeout` seconds without progress, or if stop() says so).
    """
    from rclpy._rclpy_pybind11 import RCLError
    from rclpy.duration import Duration
    deadline = time.monotonic() + timeout
    while True:
        try:
            pub.publish(msg)
            return
        except RCLError:
            if stop() or time.monotonic() > deadline:
                raise TimeoutError(f"{pub.topic_name}: the subscribers took nothing for "
                                   f"{timeout:g} s") from None
            pub.wait_for_all_acked(Duration(nanoseconds=50_000_000))


def bytes_publisher(pub) -> Callable[[bytes], None]:
    """publish(data) of CDR bytes on pub, for the per-tick writers: the rcl publisher's
    publish_raw called directly, without Publisher.publish's `with handle` and type checks
    (~2-4 us a call; the node's one thread publishes and destroys its writers). A writer
    that refuses the sample (a full KEEP_ALL history) goes through publish_waiting."""
    from rclpy._rclpy_pybind11 import RCLError
    raw = pub.handle.publish_raw

    def publish(data: bytes):
        try:
            raw(data)
        except RCLError:
            publish_waiting(pub, data)
    return publish


def wait_all_acked(pubs, timeout: float) -> bool:
    """Until every reader has acknowledged everything on every one of pubs, at most
    timeout seconds in all (a dead reader is never acknowledged: one deadline for all,
    not one per publisher). True if all were acknowledged."""
    from rclpy.duration import Duration
    deadline = time.monotonic() + timeout
    todo = list(pubs)
    while todo:
        try:
            todo = [p for p in todo if not p.wait_for_all_acked(Duration(nanoseconds=10_000_000))]
        except Exception:      # the context may be shutting down
            return False
        if todo and time.monotonic() > deadline:
            return False
    return True


class RecorderGate:
    """The plant's side of the recorder's flow control (CONTRACT.md, "Flow control").

    The stream writers are KEEP_LAST (transport.history_depth): no reader can stall them.
    The run's own recorder stays lossless because the plant does not publish State k
    while k is more than `window` ticks ahead of the recorder's progress
    (RecorderProgress.tick, the highest State tick it has written; only progress carrying
    this run's run_id counts). While it waits it takes the progress messages itself (the
    caller is inside a receive-loop handler); the subscription's callback is the same
    handler, so progress the plant's TakeLoop takes counts as well.

    Lost: no progress message for `timeout` seconds, or, while the plant waits, no new
    tick written for `timeout` seconds. Then on_lost(sentence) is called and nothing
    waits for it any more, until it writes a new tick again (on_back(sentence)). A wait
    longer than `wait_log` seconds is told once through on_wait(sentence).
    """

    def __init__(self, loop: "TakeLoop", topic: str, run_id: Callable[[], int], window: int,
                 timeout: float, on_lost: Callable[[str], None], on_back: Callable[[str], None],
                 on_wait: Callable[[str], None], wait_log: float = 1.0):
        from tslip_vp_msgs.msg import RecorderProgress
        from .topics import PROGRESS_QOS
        self.node, self.run_id = loop.node, run_id
        self.window, self.timeout, self.wait_log = int(window), float(timeout), float(wait_log)
        self.on_lost, self.on_back, self.on_wait = on_lost, on_back, on_wait
        self.tick = -1                 # the recorder's progress: highest State tick written
        self.last_message: Optional[float] = None    # wall time of this run's last progress
        self.last_advance: Optional[float] = None    # ... that showed a new tick
        self.lost = False
        self.waited = 0.0              # wall time the plant spent waiting for it [s]
        self.sub = loop.subscribe(RecorderProgress, topic, PROGRESS_QOS,
                                  lambda msg, info: self._on_progress(msg), raw=False)
        self._waitset = None

    def _on_progress(self, msg):
        if msg.run_id != self.run_id():
            return              # another run's recorder, or one that has not seen a state yet
        now = time.monotonic()
        self.last_message = now
        if msg.tick > self.tick:
            self.tick = msg.tick
            self.last_advance = now
            if self.lost:
                self.lost = False
                self.on_back(f"the recorder is back (it has written state {msg.tick}): the "
                             f"plant keeps within {self.window} ticks of it again")

    def _take(self, timeout_s: float):
        """Wait up to timeout_s for progress; handle all there is."""
        if self._waitset is None:
            self._waitset = _rclpy.WaitSet(1, 0, 0, 0, 0, 0, self.node.context.handle)
        ws = self._waitset
        ws.clear_entities()
        ws.add_subscription(self.sub.handle)
        ws.wait(int(timeout_s * 1e9))
        with self.sub.handle:
            while True:
                got = self.sub.handle.take_message(self.sub.msg_type, self.sub.raw)
                if got is None:
                    return
                self._on_progress(got[0])

    def wait(self, tick: int) -> None:
        """Before State `tick` is published: wait while it is more than the window ahead of
        the recorder, at most until the recorder counts as lost."""
        now = time.monotonic()
        if self.last_message is None:
            self.last_message = self.last_advance = now   # the clocks start at tick 0
        if self.lost:
            if tick % 100 == 0:            # a lost recorder may come back: look now and then
                self._take(0.0)
            return
        if tick - self.tick <= self.window and now - self.last_message <= self.timeout:
            return
        self._take(0.0)
        told = False
        while tick - self.tick > self.window:
            t = time.monotonic()
            if t - max(self.last_advance, now) > self.timeout:
                break                      # waiting, and it has written nothing new
            if t - now > self.wait_log and not told:
                told = True
                self.on_wait(f"waiting for the recorder: it has written state {self.tick}, "
                             f"state {tick} would be more than transport.recorder_window = "
                             f"{self.window} ticks ahead")
            self._take(0.05)
        self.waited += time.monotonic() - now
        t = time.monotonic()
        if (tick - self.tick > self.window or t - self.last_message > self.timeout):
            self.lost = True
            self.on_lost(f"the recorder made no progress for {self.timeout:g} s "
                         f"(transport.recorder_timeout; it has written state {self.tick}): "
                         "it is lost, the run goes on unrecorded")
