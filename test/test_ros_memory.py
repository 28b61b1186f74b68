"""Memory stays flat over a long run: the resident memory of bringup, the plant and the
controller grows by at most 10 bytes per tick each (256 kB over 25,000 ticks, after a
warm-up), with bringup writing its per-step table as it goes. Anything kept per tick (a
message, a float in a list: >= 32 bytes) exceeds it; the readings of a sound run grow by
0-48 kB over that span, or 140-200 kB in the controller (4-5 bytes per tick, in a malloc
arena of a Fast DDS thread: /proc/PID/smaps, 2026-12-15).

Growth that is kept per tick shows in every span; a one-off allocation does not: the
controller once grew by 456 kB between two readings 5,000 ticks apart, at tick 38-43k
with a busy core and at tick 51-61k idle, and not at all in a third run. So the run is
read over two consecutive spans, and a process fails if it grew by more than the limit in
both (one such span failed 4 of 9 runs with a busy core)."""
import dataclasses
import math
import subprocess
import sys
import time

from identity_harness import rss_kib
from ros_harness import DOMAIN_ID, LEVEL, children_of, env, scenario, unique_ns

WARM_UP = 10_000          # ticks before the first reading (pools, caches, JIT filled)
SPAN = 25_000             # ticks between the readings
MARGIN = 10_000           # ticks the run goes on after WARM_UP + 2 SPAN: a reading taken late (a
                          # loaded test process woke 2,218 ticks after the status it waited for)
                          # still has a whole SPAN after it
LIMIT_KB = 256            # 10.5 bytes per tick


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
    n_steps = int(math.ceil((WARM_UP + 2 * SPAN + MARGIN) / per_step))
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
        for _ in range(3):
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
    spans = []
    for (t0, a), (t1, b) in zip(readings, readings[1:]):
        print(f"RSS from tick {t0} to {t1}: " + ", ".join(
            f"{n} {a[n] / 1024:.1f} -> {b[n] / 1024:.1f} MB ({b[n] - a[n]:+d} kB)" for n in a))
        assert t1 - t0 >= SPAN - 2 * per_step
        spans.append({n: b[n] - a[n] for n in a})
    for n in spans[0]:
        grown = [g[n] for g in spans]
        assert min(grown) <= LIMIT_KB, (f"{n}: resident memory grew by {grown} kB over two "
                                        f"consecutive spans of {SPAN} ticks")
