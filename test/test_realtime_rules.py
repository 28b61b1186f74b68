"""The plant node's realtime rules (tslip_vp.ros.realtime) at 1 kHz, driven by a scripted
controller on a simulated clock: deterministic, no DDS.

A command answering state k with a delay of d ticks arrives before tick k + d is
integrated (d = 0: on time). The scripted controller is the real core Controller.
"""
import dataclasses
import math

import numpy as np
import pytest

from tslip_vp.config import load_scenario
from tslip_vp.core import layout as L
from tslip_vp.core.engine import Controller, Engine, Plant
from tslip_vp.ros.realtime import LatencyHistogram, Pacer, RealtimeRules, SlackGC

from ros_harness import DEFAULT

HOLD = 0.005


def _scenario(n_steps=5):
    return dataclasses.replace(load_scenario(DEFAULT), n_steps=n_steps)


class Run:
    """States, events and refusals of one scripted realtime run."""

    def __init__(self, sc, td_delay=lambda step: 0, hip_delay=lambda k: 0, td_override=None,
                 hold_timeout=HOLD):
        rate = sc.sim.control_rate
        self.plant = plant = Plant.from_scenario(sc)
        self.rules = rules = RealtimeRules(plant, rate, hold_timeout)
        ctrl = Controller(sc.controller, sc.model.d_hip, plant.observation(), sc.model.c)
        self.states, self.events, self.refusals, self.tau = [], [], [], []
        self.sent_td = {}                      # step -> command sent
        self.sent_hip = {}                     # tick -> hip torque sent
        pending = []                           # (arrival tick, order, kind, tick, payload)
        apex, steps, order = None, 0, 0
        while steps < sc.n_steps and not plant.done:
            k = plant.k
            obs = plant.observation()
            self.states.append(obs)
            rules.sent(k, k / rate)
            if k == 0 or apex is not None:
                c = ctrl.command if k == 0 else ctrl.on_apex(apex)
                if td_override is not None:
                    c = td_override(c)
                self.sent_td[c.step] = c
                pending.append((k + td_delay(c.step), order, "td", k, c))
                order += 1
                apex = None
            d = hip_delay(k)
            if d is not None:
                self.sent_hip[k] = ctrl.hip_torque(obs)
                pending.append((k + d, order, "hip", k, self.sent_hip[k]))
                order += 1
            pending.sort(key=lambda m: m[:2])
            while pending and pending[0][0] <= k:
                _, _, kind, tick, payload = pending.pop(0)
                r = (rules.on_touchdown(payload, tick) if kind == "td"
                     else rules.on_hip(tick, payload, k / rate + 1e-4))
                if r is not None:
                    self.refusals.append((k, kind, tick, r))
            assert rules.ready()
            evs = rules.tick()
            self.tau.append(float(plant.S[L.TAU]))
            for ev in evs:
                self.events.append(ev)
                if ev.type == L.EV_APEX:
                    apex, steps = ev.apex, steps + 1
        self.states.append(plant.observation())

    def first(self, etype, step):
        return next(ev for ev in self.events if ev.type == etype and int(ev.obs[L.O_STEP]) == step)


def _bits(a):
    return np.asarray(a, dtype=float).view(np.uint64).tolist()


def _event_bits(ev):
    return (ev.type, ev.reason, ev.tick, _bits(ev.obs))


@pytest.fixture(scope="module")
def on_time():
    return Run(_scenario())


def test_on_time_realtime_run_equals_the_engine(on_time):
    """With every command on time the realtime rules integrate exactly what lockstep does."""
    sc = _scenario()
    blocks = []
    eng = Engine(sc, on_ticks=blocks.append)
    eng.run()
    rows = np.concatenate(blocks)
    assert len(rows) == len(on_time.states)
    assert _bits(rows) == _bits(np.array(on_time.states))
    r = on_time.rules
    assert (r.hip_late, r.hip_missing, r.td_too_late, r.td_missing) == (0, 0, 0, 0)
    assert on_time.refusals == []
    # every answer's latency (the script's 0.1 ms) but tick 0's: the plant waits for that
    # one before its clock starts (the controller's start-up is no latency)
    assert r.latency.count == len(on_time.sent_hip) - 1 > 1000
    assert r.latency.max == pytest.approx(1e-4) and r.latency.quantile(0.5) <= r.latency.max


def _ticks_to_touchdown(run, step):
    return run.first(L.EV_TOUCHDOWN, step).tick - run.first(L.EV_APEX, step).tick


def test_a_touchdown_command_late_but_before_touchdown_is_applied_and_changes_nothing_after(on_time):
    step = 2
    flight = _ticks_to_touchdown(on_time, step)
    assert flight > 40                     # the default gait flies ~ this long after an apex
    late = Run(_scenario(), td_delay=lambda s: 30 if s == step else 0)
    assert late.refusals == []
    r = late.rules
    assert (r.td_too_late, r.td_missing) == (0, 0)
    td_on, td_late = on_time.first(L.EV_TOUCHDOWN, step), late.first(L.EV_TOUCHDOWN, step)
    assert _event_bits(td_late) == _event_bits(td_on)
    # every event and every state from the touch-down on, bit for bit
    i_on, i_late = on_time.events.index(td_on), late.events.index(td_late)
    assert [_event_bits(e) for e in late.events[i_late:]] == \
        [_event_bits(e) for e in on_time.events[i_on:]]
    assert _bits(late.states[td_on.tick:]) == _bits(on_time.states[td_on.tick:])
    # before it arrived the flight leg showed the held (previous) angle, the CoM was the same
    apex_tick = on_time.first(L.EV_APEX, step).tick
    k = apex_tick + 10
    assert late.states[k][L.O_LA] == late.sent_td[step - 1].theta_td
    assert on_time.states[k][L.O_LA] == on_time.sent_td[step].theta_td
    assert late.states[k][L.O_Y] == on_time.states[k][L.O_Y]


def test_a_touchdown_command_after_touchdown_is_refused_and_the_held_one_touches_down(on_time):
    step = 2
    flight = _ticks_to_touchdown(on_time, step)
    late = Run(_scenario(), td_delay=lambda s: flight + 3 if s == step else 0)
    assert [(kind, r.cause) for _, kind, _, r in late.refusals] == [("td", "TOO_LATE")]
    assert "after the touch-down" in late.refusals[0][3].reason
    r = late.rules
    assert (r.td_too_late, r.td_missing) == (1, 1)
    td = late.first(L.EV_TOUCHDOWN, step)
    # the foot came down at the previous step's angle, re-issued for this step
    assert td.obs[L.O_LA] == late.sent_td[step - 1].theta_td != late.sent_td[step].theta_td
    assert late.plant.status == "running" or late.plant.status == "fall"


def test_a_touchdown_command_that_would_put_the_foot_below_the_ground_is_refused(on_time):
    step = 2
    flight = _ticks_to_touchdown(on_time, step)
    steep = lambda c: dataclasses.replace(c, theta_td=math.pi / 2) if c.step == step else c
    late = Run(_scenario(), td_delay=lambda s: flight - 5 if s == step else 0, td_override=steep)
    assert [(kind, r.cause) for _, kind, _, r in late.refusals] == [("td", "TOO_LATE")]
    assert "below the ground" in late.refusals[0][3].reason
    r = late.rules
    assert (r.td_too_late, r.td_missing) == (1, 1)
    td = late.first(L.EV_TOUCHDOWN, step)
    assert td.type == L.EV_TOUCHDOWN and td.obs[L.O_LA] == late.sent_td[step - 1].theta_td
    assert not any(ev.reason == L.R_TRIP for ev in late.events)
    # refused means untouched: the same touch-down as a run where it never came
    never = Run(_scenario(), td_delay=lambda s: 10**9 if s == step else 0, td_override=steep)
    assert _event_bits(never.first(L.EV_TOUCHDOWN, step)) == _event_bits(td)


def test_hold_rule_holds_the_newest_torque_for_hold_timeout_then_zero(on_time):
    step = 1
    td = on_time.first(L.EV_TOUCHDOWN, step).tick
    assert on_time.first(L.EV_TAKEOFF, step).tick - td > 40
    gap = range(td + 10, td + 20)          # ten ticks of stance without their own torque
    late_tick = td + 12                    # ... except this one, which arrives 2 ticks late
    delay = lambda k: None if k in gap and k != late_tick else 2 if k == late_tick else 0
    run = Run(_scenario(3), hip_delay=delay)
    r = run.rules
    assert (r.hip_missing, r.hip_late) == (len(gap), 1)
    assert r.hip_late + (run.plant.k - r.hip_missing) == len(run.sent_hip)
    assert r.hip_newest == max(run.sent_hip) == run.plant.k - 1    # the newest one received
    for k in range(td + 1, run.plant.k):
        if k in gap:
            # the newest torque by tick that had arrived, while at most 5 ticks old; else zero
            newest = late_tick if k >= late_tick + 2 else td + 9
            expect = run.sent_hip[newest] if k - newest <= 5 else 0.0
        elif run.states[k][L.O_PHASE] == 1.0 and run.states[k + 1][L.O_PHASE] == 1.0:
            expect = run.sent_hip[k]
        else:
            continue
        assert run.tau[k] == expect, (k, run.tau[k], expect)
    assert any(run.tau[k] == 0.0 for k in gap) and any(run.tau[k] != 0.0 for k in gap)


def test_step_zero_waits_for_its_command_and_counts_add_up():
    sc = _scenario(2)
    plant = Plant.from_scenario(sc)
    rules = RealtimeRules(plant, sc.sim.control_rate, HOLD)
    assert not rules.ready()
    ctrl = Controller(sc.controller, sc.model.d_hip, plant.observation(), sc.model.c)
    assert rules.on_hip(0, 0.0, 0.0) is None
    assert rules.on_hip(5, 0.0, 0.0).cause == "NOT_DUE"              # a tick not published
    assert rules.on_hip(0, float("nan"), 0.0).cause == "INVALID"
    assert rules.on_touchdown(dataclasses.replace(ctrl.command, step=1), 0).cause == "NOT_DUE"
    assert rules.on_touchdown(ctrl.command, 0) is None and rules.ready()
    assert rules.on_touchdown(ctrl.command, 0).cause == "NOT_DUE"     # none due any more
    rules.tick()
    assert rules.on_hip(0, 1.0, 0.0) is None and rules.hip_late == 1  # after its tick
    assert rules.held_tau == 0.0     # not newer than the tick-0 torque it followed


def test_pacer_counts_overruns_and_restarts_the_schedule():
    p = Pacer(0.001, 10.0)
    p.started(10.0)
    assert p.deadline == pytest.approx(10.001)
    p.started(10.0015)                    # half a period late: on schedule
    assert p.deadline == pytest.approx(10.002) and p.overruns == 0
    p.started(10.0100)                    # 8 periods late: an overrun, the schedule restarts
    assert p.overruns == 1 and p.overrun_max == pytest.approx(0.008)
    assert p.deadline == pytest.approx(10.011)
    assert p.wait(10.0105) == pytest.approx(0.0005)
    p.started(10.0110)
    # 4 ticks: their periods plus the overrun's delay
    assert p.lost == pytest.approx(0.008) and p.span(99.0) == pytest.approx(0.004 + 0.008)


def test_latency_histogram_quantiles_within_a_bin_and_bounded_memory():
    rng = np.random.default_rng(3)
    xs = np.exp(rng.normal(math.log(3e-4), 1.0, 200_000))
    h = LatencyHistogram()
    for x in xs:
        h.add(float(x))
    assert len(h.counts) == h.n_bins < 1000
    s = np.sort(xs)
    for q in (0.5, 0.99):
        exact = s[int(math.ceil(q * len(s))) - 1]
        assert exact <= h.quantile(q) <= exact * 10 ** (1 / h.per_decade) * (1 + 1e-12)
    assert h.max == s[-1] and h.quantile(1.0) == s[-1]


def test_slack_gc_collects_young_garbage_and_the_older_generations_by_their_counts():
    import gc
    import weakref
    assert gc.isenabled()

    class Node:
        pass
    slack = SlackGC(threshold=200)
    gc.collect()
    keep = [[] for _ in range(100)]        # below the threshold: nothing is collected
    a = Node()
    a.self = a                             # a cycle: only the collector frees it
    alive = weakref.ref(a)
    del a
    before = gc.get_count()[0]
    slack()
    assert gc.get_count()[0] >= before and alive() is not None
    keep += [[] for _ in range(300)]       # over it: a collection, the cycle freed
    slack()
    assert alive() is None and gc.get_count()[0] < 200
    # generation 1 every 10th collection (the collector's threshold), 2 every 10th of those
    seen = []
    gc.callbacks.append(lambda phase, info: seen.append(info["generation"])
                        if phase == "stop" else None)
    try:
        gc.collect()
        for _ in range(100):
            keep += [[] for _ in range(250)]
            slack()
    finally:
        gc.callbacks.pop()
    gens = seen[1:]
    assert gens.count(2) >= 1 and 8 <= gens.count(1) + gens.count(2) <= 11 and \
        gens.count(0) >= 85, gens


def test_cpu_latency_request_is_held_while_open_refused_with_a_reason_and_released(tmp_path):
    """transport.cpu_latency_us: the PM QoS request (CpuLatency) writes its bound to the
    device and keeps the file open, never into a child process; close() and the end of a
    `with` (an exception included) release it; a device that cannot be opened or written is
    a refusal with its reason, never an error; < 0 asks for nothing."""
    import os
    import struct
    import subprocess
    import sys
    from tslip_vp.core.params import ParameterError
    from tslip_vp.ros.common import check_cpu_latency
    from tslip_vp.ros.realtime import CpuLatency

    def is_open(fd):
        try:
            os.fstat(fd)
            return True
        except OSError:
            return False

    # a stand-in device (a regular file): what is written, how it is held
    dev = tmp_path / "cpu_dma_latency"
    dev.write_bytes(b"")
    cl = CpuLatency(25, str(dev))
    assert cl.held and cl.error == "" and "request of 25 us held" in cl.text()
    assert dev.read_bytes() == struct.pack("i", 25)
    assert os.readlink(f"/proc/self/fd/{cl.fd}") == str(dev)
    # a child (even one told to keep its fds) never holds it after this process ends
    child = subprocess.run([sys.executable, "-c", f"import os; os.fstat({cl.fd})"],
                           close_fds=False, capture_output=True)
    assert child.returncode != 0, "the request's file went into a child process"
    fd = cl.fd
    cl.close()
    assert not cl.held and not is_open(fd)
    cl.close()                                  # idempotent
    with pytest.raises(RuntimeError):
        with CpuLatency(0, str(dev)) as cl:
            fd = cl.fd
            assert is_open(fd)
            raise RuntimeError("the run failed")
    assert not cl.held and not is_open(fd)

    # refused: no device, or one that takes no write; said why, nothing held
    for bad, why in ((tmp_path / "missing", "cannot open"), ("/proc/version", "")):
        before = set(os.listdir("/proc/self/fd"))
        cl = CpuLatency(0, str(bad))
        assert not cl.held and str(bad) in cl.error and why in cl.error, cl.error
        assert "no PM QoS request of 0 us" in cl.text() and cl.error in cl.text()
        assert set(os.listdir("/proc/self/fd")) <= before, "a refused request left a file open"
    off = CpuLatency(-1, str(dev))
    assert not off.held and off.error == "" and "no PM QoS request" in off.text()

    # the real device where this process may write it: while held, the kernel's bound (the
    # smallest of every request) is at most ours
    if os.access(CpuLatency.DEVICE, os.W_OK):
        with CpuLatency(123) as cl:
            assert cl.held, cl.text()
            with open(CpuLatency.DEVICE, "rb") as f:
                assert struct.unpack("i", f.read(4))[0] <= 123

    for v in (0, 50, -1):
        check_cpu_latency({"transport.cpu_latency_us": v})
    for v in (True, 0.5, "0", 2**31):
        with pytest.raises(ParameterError, match="transport.cpu_latency_us"):
            check_cpu_latency({"transport.cpu_latency_us": v})
