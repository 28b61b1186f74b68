"""transport.cpu (common.pin_to_cpu / check_cpu): every thread of the process, those running
when it is called and those started later, runs on that one CPU; a value that is not a CPU
this process may use is refused naming the parameter. In a child process (the test's own
threads stay where they are). (~1 s)"""
import json
import os
import subprocess
import sys

import pytest

from tslip_vp.core.params import ParameterError
from tslip_vp.ros.common import check_cpu

CHILD = r"""
import json, os, sys, threading
from tslip_vp.ros.common import pin_to_cpu
cpu = int(sys.argv[1])
stop = threading.Event()
before = [threading.Thread(target=stop.wait) for _ in range(3)]
for t in before:
    t.start()
n = pin_to_cpu(cpu)
now = [sorted(os.sched_getaffinity(int(tid))) for tid in os.listdir("/proc/self/task")]
later = []
t = threading.Thread(target=lambda: later.append(sorted(os.sched_getaffinity(0))))
t.start(); t.join()
stop.set()
print(json.dumps({"n": n, "now": now, "later": later[0], "none": pin_to_cpu(-1)}))
"""


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs two CPUs")
def test_every_thread_now_and_later_runs_on_the_cpu():
    cpu = sorted(os.sched_getaffinity(0))[-1]
    out = subprocess.run([sys.executable, "-c", CHILD, str(cpu)], capture_output=True,
                         text=True, timeout=60, check=True).stdout
    r = json.loads(out.strip().splitlines()[-1])
    # the main thread, the three, and any an import started (numpy's BLAS threads)
    assert r["n"] == len(r["now"]) >= 4
    assert all(a == [cpu] for a in r["now"]) and r["later"] == [cpu]
    assert r["none"] == 0


@pytest.mark.parametrize("bad", [True, 1.0, "1", 10_000])
def test_a_value_that_is_not_a_usable_cpu_is_refused(bad):
    with pytest.raises(ParameterError, match="transport.cpu"):
        check_cpu({"transport.cpu": bad})


def test_none_and_a_usable_cpu_pass():
    for ok in (-1, min(os.sched_getaffinity(0))):
        check_cpu({"transport.cpu": ok})
