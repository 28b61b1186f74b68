"""Memory stays flat over a long run: the resident memory of bringup, the plant and the
controller grows by at most 10 bytes per tick each, as the median of ten spans of 5,000
ticks (after a warm-up), with bringup writing its per-step table as it goes. Anything kept
per tick (a message, a float in a list: >= 32 bytes) shows in every span and exceeds it (a
float appended per answered state in the controller: median 46.5 bytes per tick, spans
33-76); a sound run's medians are 1-2.5 bytes per tick (mem8, 2026-12-15).

A one-off allocation shows in one span, which the median leaves out. The plant's brk heap
grew by 0.2-1.8 MB at once between two readings in 7 of 10 runs of 100k ticks (tick
20-80k), the controller's in 1 of 10, often both in the same span. Each of the 21 heap
extensions perf recorded in three runs (plant and controller, after tick 10k) was a Fast
DDS writer's list of the samples a reader has not acknowledged yet growing
(ReaderProxy::add_change, a std::vector reserve in DataWriter write): it keeps the capacity
it reached once acknowledgements fell behind, at most the history depth (5000) per matched
reliable reader. The two consecutive 25,000-tick spans this test
read before failed when such a span followed one that grew faster under load (controller
284 / 532 kB). That steady growth, 4-5.5 bytes per tick over the first ~100k ticks, was
CPython 3.11 keeping the 20-item tuples each decoded ContactEvent freed (up to 2000, 0.4
MB; wire.ContactState): test_contact_decoding_keeps_no_memory checks the decode in a fresh
interpreter, where that free list is not yet full and hides nothing."""
import dataclasses
import math
import statistics
import subprocess
import sys
import time

from identity_harness import rss_kib
from ros_harness import DOMAIN_ID, LEVEL, children_of, env, scenario, unique_ns

WARM_UP = 10_000          # ticks before the first reading (pools, caches, JIT filled; the
                          # stream writers' histories, 5000 samples, full)
SPAN = 5_000              # ticks between the readings
N_SPANS = 10
MARGIN = 10_000           # ticks the run goes on after WARM_UP + N_SPANS SPAN: a reading taken
                          # late (a loaded test process woke 2,218 ticks after the status it
                          # waited for) still has a whole SPAN after it
LIMIT = 10.0              # [bytes per tick] the median span's growth may reach (issue 11: 1 MB per
                          # 100k ticks)


def _role(pid: int) -> str:
    with open(f"/proc/{pid}/cmdline", "rb") as f:
        args = f.read().split(b"\0")
    for name in ("plant", "controller"):
        if any(a.endswith(name.encode()) or a.endswith(f"{name}_node".encode()) for a in args):
            return name
    return ""


def test_rss_of_bringup_plant_and_controller_is_flat_over_a_long_run(tmp_path):
    from tslip_vp.config import load_scenario
    from tslip_vp.core.engine import Engine
    from tslip_vp.ros.monitor import BackgroundSpin, EpisodeMonitor
    path = scenario(tmp_path, "long", n_steps=10, terrain=LEVEL)
    eng = Engine(load_scenario(path))
    eng.run()
    per_step = eng.summary.ticks / eng.summary.steps
    n_steps = int(math.ceil((WARM_UP + N_SPANS * SPAN + MARGIN) / per_step))
    path = scenario(tmp_path, "long", n_steps=n_steps, terrain=LEVEL)
    ns = unique_ns("rss")
    spin = BackgroundSpin(DOMAIN_ID)
    mon = spin.add(EpisodeMonitor("rss_monitor", namespace=ns, context=spin.context))
    spin.start()
    table = tmp_path / "steps.csv"
    p = subprocess.Popen([sys.executable, "-m", "tslip_vp.cli", "run", str(path), "--namespace",
                          ns, "--quiet", "--csv", str(table)], env=env(), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        readings = []
        for _ in range(N_SPANS + 1):
            # each reading SPAN ticks after the one before, however late that was taken
            threshold = readings[-1][0] + SPAN if readings else WARM_UP
            # the latched status comes once per step: read the memory as soon as it passes
            assert mon.wait_for(lambda: mon.statuses and mon.statuses[-1].ticks >= threshold
                                or mon.final is not None, 900), "the run did not get there"
            assert mon.final is None, f"the run ended early: {mon.final.status} {mon.final.reason}"
            ticks = mon.statuses[-1].ticks
            pids = {_role(k): k for k in children_of(p.pid)}
            pids["bringup"] = p.pid
            assert {"plant", "controller", "bringup"} <= set(pids), pids
            readings.append((ticks, {n: rss_kib(pids[n]) for n in ("bringup", "plant",
                                                                   "controller")}))
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, out[-2000:] + err[-2000:]
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
        spin.close()
    # the table, written row by row, has every step
    rows = table.read_text().splitlines()
    assert [int(r.split(",")[0]) for r in rows[1:]] == list(range(n_steps))
    rates = {n: [] for n in readings[0][1]}      # bytes per tick of each span
    for (t0, a), (t1, b) in zip(readings, readings[1:]):
        print(f"RSS from tick {t0} to {t1}: " + ", ".join(
            f"{n} {a[n] / 1024:.1f} -> {b[n] / 1024:.1f} MB ({b[n] - a[n]:+d} kB)" for n in a))
        assert t1 - t0 >= SPAN - 2 * per_step
        for n in a:
            rates[n].append((b[n] - a[n]) * 1024 / (t1 - t0))
    for n, r in rates.items():
        assert statistics.median(r) <= LIMIT, (
            f"{n}: resident memory grew by {statistics.median(r):.1f} bytes per tick (median "
            f"of {len(r)} spans of {SPAN} ticks; each: {[round(x, 1) for x in r]})")


def test_contact_decoding_keeps_no_memory():
    """The controller's decode of a ContactEvent (wire.ContactWire) leaves nothing allocated:
    one that froze a 20-item tuple per event (CPython 3.11's free list of them is only
    filled, up to 2000; python/cpython#121439) holds ~2000 more blocks after 3000 events.
    A fresh interpreter: in this one that free list may be full already."""
    code = """if True:
        import sys
        import numpy as np
        from tslip_vp.core import layout as L
        from tslip_vp.core.engine import Event
        from tslip_vp.ros.wire import ContactWire
        w = ContactWire(run_id=7)
        data = w.encode(Event(1, 0, 5, np.arange(L.N_O, dtype=float)))
        for _ in range(100):
            w.decode(data)
        before = sys.getallocatedblocks()
        for _ in range(3000):
            w.decode(data)
        print(sys.getallocatedblocks() - before)"""
    p = subprocess.run([sys.executable, "-c", code], env=env(), capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    assert int(p.stdout.split()[-1]) < 200, f"{p.stdout.split()[-1]} blocks after 3000 decodes"
