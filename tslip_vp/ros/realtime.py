"""The realtime rules of the plant node, without ROS (msg_defs/.../CONTRACT.md, "Realtime").

The plant node in `transport.mode: realtime` integrates one tick per control period
of the wall clock with whatever commands have arrived. What it does with each command
and at each tick is here, on a core Plant and plain numbers, so a scripted controller
and a simulated clock can drive it deterministically (test/test_realtime_rules.py);
the node only converts messages, publishes and waits.

- Hip torque: the command for tick k if it arrived before tick k is integrated;
  else the newest valid one received (by tick) while at most `hold_timeout` old in
  simulation time; else zero. A tick without its own command counts as missing; a
  command arriving after its tick counts as late (and is held if it is the newest).
- Touch-down command (a leg controller takes an angle at any time of the flight):
  one that arrives while the plant awaits it is applied at once; if the apex tick
  is integrated before it arrives, the previous step's command is held (re-issued
  for the new step) and the step's own command is still applied when it arrives,
  as long as the foot has not touched down and the new angle does not put the
  foot below the ground (the touch-down is then exactly the one of a command
  applied at the apex). Otherwise it is refused as too late, never a trip. A
  touch-down made with the held command counts as missing.
- Pacing: tick k starts at its deadline; one that starts more than a period late is
  an overrun (counted, the largest delay kept) and the schedule restarts from it
  (the simulated world pauses while the plant cannot run, rather than catching up in
  a burst that no controller could answer).
- Latency (state k published -> hip torque k received) goes into a histogram:
  bounded memory however long the run. Tick 0 is not in it: the plant waits for its
  answer (the controller builds itself from that state) before the wall clock starts.
- Python's cyclic garbage collector runs between ticks (SlackGC), not inside one.
- CPU wake-up latency: while the run lasts the node holds a PM QoS request
  (CpuLatency, /dev/cpu_dma_latency): the CPUs do not enter idle states slower to
  leave than that, so a sleeping tick wakes on time.
"""
from __future__ import annotations

import array
import dataclasses
import gc
import math
import os
import struct
import time
from typing import Dict, List, NamedTuple, Optional

from ..core import layout as L
from ..core.apex import Command
from ..core.engine import CommandRefused, CommandTooLate, Event, Plant


class Refusal(NamedTuple):
    cause: str          # INVALID | NOT_DUE | TOO_LATE (CommandRefusal constants)
    reason: str


class LatencyHistogram:
    """Log-spaced bins (`per_decade` per factor 10) from `lo` to `hi` seconds: quantiles to
    within one bin (2.3 % at 100 per decade), the exact maximum, fixed memory."""

    def __init__(self, lo: float = 1e-6, hi: float = 100.0, per_decade: int = 100):
        self.lo, self.per_decade = lo, per_decade
        self._scale = per_decade / math.log(10.0)
        self.n_bins = int(math.ceil(math.log10(hi / lo) * per_decade)) + 1
        self.counts = [0] * self.n_bins
        self.count = 0
        self.max = 0.0

    def add(self, x: float):
        if x > self.max:
            self.max = x
        self.count += 1
        i = int(math.log(x / self.lo) * self._scale) + 1 if x > self.lo else 0
        self.counts[i if i < self.n_bins else self.n_bins - 1] += 1

    def upper(self, i: int) -> float:
        """Upper edge of bin i (bin 0: everything up to lo)."""
        return self.lo * 10.0 ** (i / self.per_decade)

    def quantile(self, q: float) -> float:
        """The q-quantile, as the upper edge of its bin (never above the maximum); 0 if empty."""
        if not self.count:
            return 0.0
        rank = max(1, int(math.ceil(q * self.count)))
        seen = 0
        for i, c in enumerate(self.counts):
            seen += c
            if seen >= rank:
                return min(self.upper(i), self.max)
        return self.max


class Pacer:
    """Deadlines of the realtime ticks; counts overruns (a tick started more than one period
    after its deadline) and restarts the schedule after one. The paced span (first deadline
    to the end of the last tick's period) is then the ticks' periods plus `lost`, the sum
    of the overruns' delays, plus less than one period."""

    def __init__(self, period: float, start: float):
        self.period = period
        self.start = self.deadline = start
        self.last_start = None
        self.overruns = 0
        self.overrun_max = 0.0
        self.lost = 0.0

    def span(self, now: float) -> float:
        """Wall time from the first deadline to the end of the last started tick's period
        (to now before the first tick)."""
        if self.last_start is None:
            return now - self.start
        return self.last_start + self.period - self.start

    def wait(self, now: float) -> float:
        """Seconds until the next tick is due (<= 0: due now)."""
        return self.deadline - now

    def started(self, now: float):
        """A tick starts now (at or after its deadline): account for it, set the next deadline."""
        late = now - self.deadline
        self.last_start = now
        if late > self.period:
            self.overruns += 1
            self.lost += late
            if late > self.overrun_max:
                self.overrun_max = late
            self.deadline = now + self.period
        else:
            self.deadline += self.period


class SlackGC:
    """Python's cyclic collector in the slack of the period, not inside a tick.

    The automatic collector starts a generation-0 collection when allocations outrun
    deallocations by its threshold (700), wherever that happens: in the plant about every
    250 ticks, 0.15-0.25 ms each (measured), possibly between the deadline and the state's
    publication. Called after a tick is published, this runs the same collection a little
    earlier (at `threshold` < 700), and generations 1 and 2 by the collector's own counts
    (every 10th of the one below), so the automatic one rarely has to."""

    def __init__(self, threshold: int = 500):
        self.threshold = threshold
        self.t1, self.t2 = gc.get_threshold()[1:]

    def __call__(self):
        c0, c1, c2 = gc.get_count()
        if c0 < self.threshold:
            return
        gc.collect(2 if c1 + 1 >= self.t1 and c2 + 1 >= self.t2 else 1 if c1 + 1 >= self.t1 else 0)


class CpuLatency:
    """A PM QoS CPU latency request (Linux /dev/cpu_dma_latency) held while this is open.

    Writing a latency bound (a 32-bit int, microseconds) to the device and keeping the file
    open asks the kernel that no CPU enters an idle state slower to leave than that; the
    request ends when the file is closed, by close() or by the kernel when the process
    ends (a crash or SIGKILL included: nothing is left behind). The file is opened
    close-on-exec, so a child process never keeps the request after this one ends. On this
    VM (cpuidle haltpoll, guest_halt_poll_ns 0) a bound of 0 us keeps idle vCPUs polling
    instead of halting: a woken thread starts without waiting for its vCPU to be resumed
    (CONTRACT.md "Realtime" gives the measured effect). The cost: idle CPUs spin, for the
    whole machine, while the request is held. `us` < 0: no request. Opening the device
    needs root (or write permission on it); refused, the reason is in `error`."""

    DEVICE = "/dev/cpu_dma_latency"

    def __init__(self, us: int, device: str = DEVICE):
        self.us, self.device = int(us), device
        self.fd: Optional[int] = None
        self.error = ""
        if self.us < 0:
            return
        try:
            fd = os.open(device, os.O_RDWR | os.O_CLOEXEC)
        except OSError as e:
            self.error = f"cannot open {device}: {e.strerror or e}"
            return
        try:
            os.write(fd, struct.pack("i", self.us))
        except (OSError, struct.error) as e:
            os.close(fd)
            self.error = f"cannot write {self.us} to {device}: {getattr(e, 'strerror', None) or e}"
            return
        self.fd = fd

    @property
    def held(self) -> bool:
        return self.fd is not None

    def text(self) -> str:
        """What this request is, for a log or summary line."""
        if self.us < 0:
            return "CPU latency: no PM QoS request (transport.cpu_latency_us < 0)"
        if self.held:
            return f"CPU latency: PM QoS request of {self.us} us held ({self.device})"
        return (f"CPU latency: no PM QoS request of {self.us} us ({self.error}; it needs root or "
                f"write access to {self.device}): idle CPUs may be slow to wake a tick")

    def log(self, logger) -> "CpuLatency":
        """Say text() in a node's log: a warning if a request was made and refused."""
        (logger.info if self.held or self.us < 0 else logger.warning)(self.text())
        return self

    def close(self):
        if self.fd is not None:
            fd, self.fd = self.fd, None
            os.close(fd)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class TickTrace:
    """A per-tick record of a realtime run, for finding out why answers were late
    (bench/bench_realtime.py --trace decomposes it): with the environment variable
    TSLIP_VP_RT_TRACE=DIR a node appends a row of floats per event to named tables, in
    `array('d')`s (~1 us a row, 8 bytes a value; at most `limit` values
    in all: a forgotten variable cannot fill the memory of a long run), and writes them to
    DIR/<node>-<pid>.npz at exit. Times are time.time() (the clock of DDS's timestamps);
    `mono` is time.time() - time.monotonic() at creation. Not set: no trace, no cost
    (callers hold None)."""

    ENV = "TSLIP_VP_RT_TRACE"

    def __init__(self, directory: str, node: str, tables: Dict[str, tuple],
                 limit: int = 50_000_000):
        self.path = os.path.join(directory, f"{node}-{os.getpid()}.npz")
        self.fields = dict(tables)
        self.rows = {name: array.array("d") for name in tables}
        self.limit, self.n = limit, 0
        self.mono = time.time() - time.monotonic()

    @classmethod
    def from_env(cls, node: str, tables: Dict[str, tuple]) -> Optional["TickTrace"]:
        d = os.environ.get(cls.ENV)
        return cls(d, node, tables) if d else None

    def add(self, table: str, *values):
        if self.n < self.limit:
            self.n += len(values)
            self.rows[table].extend(values)

    def write(self):
        import numpy as np
        os.makedirs(os.path.dirname(self.path) or ".", exist_ok=True)
        out = {"mono": np.array(self.mono)}
        for name, fields in self.fields.items():
            out[name] = np.frombuffer(self.rows[name], dtype=float).reshape(-1, len(fields))
            out[name + "_fields"] = np.array(fields)
        np.savez(self.path, **out)


class RealtimeRules:
    """A core Plant run by the realtime rules above; feed it commands and call tick()."""

    SENT_RING = 4096     # ticks whose publication time is kept for the latency

    def __init__(self, plant: Plant, rate: float, hold_timeout: float):
        self.plant, self.rate, self.hold_timeout = plant, rate, hold_timeout
        self.hip: Dict[int, float] = {}       # tick (not integrated yet) -> torque
        self.held_tau, self.held_tick = 0.0, -1
        self.command: Optional[Command] = None     # the touch-down command in force
        self.holding = False     # this step flies on the previous step's command
        self.hip_late = self.hip_missing = 0
        self.hip_newest = -1     # the newest tick of a valid hip torque received (one writer
                                 # delivers in order: every tick up to it has arrived)
        self.td_too_late = self.td_missing = 0
        self.latency = LatencyHistogram()
        self._sent_tick = [-1] * self.SENT_RING
        self._sent_wall = [0.0] * self.SENT_RING

    # -- inputs ---------------------------------------------------------------------
    def sent(self, tick: int, wall: float):
        """State `tick` was published at `wall` (for the latency of its hip torque)."""
        j = tick % self.SENT_RING
        self._sent_tick[j], self._sent_wall[j] = tick, wall

    def on_hip(self, tick: int, tau: float, wall: float) -> Optional[Refusal]:
        """A hip torque for `tick` arrived at `wall`; a Refusal if it is not taken."""
        p = self.plant
        try:
            p.validate_torque(tau)
        except CommandRefused as e:
            return Refusal("INVALID", str(e))
        k = p.k
        if tick > k:
            return Refusal("NOT_DUE", f"hip torque for tick {tick}: the plant is at tick {k}")
        if tick > self.hip_newest:
            self.hip_newest = tick
        j = tick % self.SENT_RING
        if tick and self._sent_tick[j] == tick:      # tick 0: start-up, before the clock
            self.latency.add(wall - self._sent_wall[j])
        if tick < k:
            self.hip_late += 1
            if tick > self.held_tick:
                self.held_tau, self.held_tick = tau, tick
            return None
        if tick in self.hip:
            return Refusal("NOT_DUE", f"a hip torque for tick {tick} was received already")
        self.hip[tick] = tau
        return None

    def on_touchdown(self, c: Command, tick: int) -> Optional[Refusal]:
        """A touch-down command answering state `tick` arrived; applied at once if it can act."""
        p = self.plant
        k = p.k
        if tick > k:
            return Refusal("NOT_DUE", f"touch-down command for tick {tick}: the plant is at tick {k}")
        if c.step < p.step:
            self.td_too_late += 1
            return Refusal("TOO_LATE", f"touch-down command for step {c.step} arrived in step "
                                       f"{p.step}")
        if c.step > p.step or not (p.awaiting_command or self.holding):
            return Refusal("NOT_DUE", f"no touch-down command is due for step {c.step} "
                                      f"(the plant is at step {p.step}, tick {k})")
        try:
            if p.awaiting_command:
                p.apply_command(c)
            else:
                p.replace_command(c)
        except CommandTooLate as e:
            self.td_too_late += 1
            return Refusal("TOO_LATE", str(e))
        except CommandRefused as e:
            return Refusal("INVALID", str(e))
        self.command, self.holding = c, False
        return None

    # -- the tick -----------------------------------------------------------------------
    def ready(self) -> bool:
        """Whether tick() can run (at step 0 there is no previous command to hold)."""
        return not self.plant.awaiting_command or self.command is not None

    def tick(self) -> List[Event]:
        """Integrate the plant's tick k -> k+1 now, with what has arrived."""
        p = self.plant
        k = p.k
        if p.awaiting_command:
            if self.command is None:
                raise CommandRefused(f"no touch-down command for step {p.step} to hold")
            last = self.command
            p.apply_command(dataclasses.replace(last, step=p.step))
            self.holding = True
        tau = self.hip.pop(k, None)
        if tau is not None:
            self.held_tau, self.held_tick = tau, k
        else:
            self.hip_missing += 1
            fresh = self.held_tick >= 0 and (k - self.held_tick) / self.rate <= self.hold_timeout
            tau = self.held_tau if fresh else 0.0
        if self.hip:
            for old in [t for t in self.hip if t <= k]:
                del self.hip[old]
        events = p.tick(tau)
        for ev in events:
            if ev.type == L.EV_TOUCHDOWN and self.holding:
                self.td_missing += 1
            elif ev.type == L.EV_APEX:
                self.holding = False
        return events


def realtime_text(c) -> str:
    """The summary line's part about late commands, overruns and latency (a dict of
    EpisodeStatus field names, or the message itself)."""
    g = c.get if isinstance(c, dict) else lambda n: getattr(c, n)
    newest = c.get("hip_newest") if isinstance(c, dict) else None     # the plant's own line
    text = (f"hip torques: {g('hip_torques_late')} late, {g('hip_torques_missing')} missing"
            f"{'' if newest is None else ' (received up to tick %d)' % newest}; "
            f"touch-downs: {g('touchdowns_too_late')} too late, {g('touchdowns_missing')} missing")
    if g("latency_max") > 0 or g("overruns"):
        lost = c.get("overrun_lost") if isinstance(c, dict) else None
        text += (f"; overruns: {g('overruns')} (max {1e3 * g('overrun_max'):.2f} ms"
                 f"{'' if lost is None else ', %.3f s lost in all' % lost}); "
                 f"state -> hip torque latency p50 {1e3 * g('latency_p50'):.3f} ms, "
                 f"p99 {1e3 * g('latency_p99'):.3f} ms, max {1e3 * g('latency_max'):.2f} ms")
    return text
