"""bench_dds.SameCpu, the benchmark's "same CPU" column: two processes that wake each other
(a pipe ping-pong, as a lockstep pair does over DDS), pinned by taskset, are seen on the same
CPU in every counted sample when both are on one CPU and in none when each has its own; an
idle pair is not counted at all. (~2 s)"""
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
from bench_dds import SameCpu, placement_prefix  # noqa: E402

# the pong echoes what the ping writes until the pipe closes; the ping writes for `secs` s
PONG = "import os\nwhile True:\n    b = os.read(0, 1)\n    if not b: break\n    os.write(1, b)\n"
PING = ("import os, sys, time\nr, w = int(sys.argv[1]), int(sys.argv[2])\n"
        "end = time.monotonic() + float(sys.argv[3])\nwhile time.monotonic() < end:\n"
        "    os.write(w, b'x'); os.read(r, 1)\n")
IDLE = "import time\ntime.sleep(float(__import__('sys').argv[1]))\n"

needs_two = pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs two CPUs")


def _pair(prefix, secs=0.6, idle=False):
    """Run a ping-pong pair (or two sleepers) under the placement's prefixes, watched."""
    if idle:
        a = subprocess.Popen(list(prefix["plant"]) + [sys.executable, "-c", IDLE, str(secs)])
        b = subprocess.Popen(list(prefix["controller"]) + [sys.executable, "-c", IDLE, str(secs)])
    else:
        to_pong_r, to_pong_w = os.pipe()
        to_ping_r, to_ping_w = os.pipe()
        b = subprocess.Popen(list(prefix["controller"]) + [sys.executable, "-c", PONG],
                             stdin=to_pong_r, stdout=to_ping_w)
        a = subprocess.Popen(list(prefix["plant"]) + [sys.executable, "-c", PING,
                             str(to_ping_r), str(to_pong_w), str(secs)],
                             pass_fds=(to_ping_r, to_pong_w))
        for fd in (to_pong_r, to_ping_w, to_ping_r, to_pong_w):
            os.close(fd)
    watch = SameCpu(a.pid, b.pid)
    try:
        assert a.wait(30) == 0
        assert b.wait(30) == 0
    finally:
        watch.stop()
        for p in (a, b):
            if p.poll() is None:
                p.kill()
    return watch


@needs_two
def test_a_pair_on_one_cpu_is_always_on_the_same_cpu():
    cpu = sorted(os.sched_getaffinity(0))[-1]
    w = _pair(placement_prefix("one", cpu))
    assert w.both > 0, "no sample counted: the pair did not exchange"
    assert w.same == w.both and w.share() == 1.0


@needs_two
def test_a_pair_on_two_cpus_is_never_on_the_same_cpu():
    cpus = sorted(os.sched_getaffinity(0))[:2]
    w = _pair(placement_prefix("two", 0, tuple(cpus)))
    assert w.both > 0, "no sample counted: the pair did not exchange"
    assert w.same == 0 and w.share() == 0.0


@needs_two
def test_an_idle_pair_is_not_counted():
    cpu = sorted(os.sched_getaffinity(0))[-1]
    w = _pair(placement_prefix("one", cpu), secs=0.3, idle=True)
    assert w.both == 0 and w.share() != w.share()      # nan: nothing to say


def test_free_has_no_prefix():
    assert placement_prefix("free", 1) == {"plant": (), "controller": ()}
