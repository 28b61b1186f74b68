"""Shared by the test_ros_identity_* tests: outside peers as separate processes, bringup
processes, and the plant's memory. Waits are on lines, messages and exit codes with deadlines."""
from __future__ import annotations

import os
import select
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import List, Optional

from ros_harness import env

PEER = Path(__file__).resolve().parent / "dds_peer.py"


class Peer:
    """test/dds_peer.py MODE in its own process, on the namespace of a simulation."""

    def __init__(self, mode: str, namespace: str, *args, tmp: Optional[Path] = None):
        self.err_path = Path(tmp or "/tmp") / f"peer_{mode}_{os.getpid()}_{id(self)}.err"
        self.err = open(self.err_path, "w")
        cmd = [sys.executable, str(PEER), mode, "--namespace", namespace, *map(str, args)]
        self.popen = subprocess.Popen(cmd, env=env(), stdout=subprocess.PIPE, stderr=self.err,
                                      text=True, start_new_session=True)
        self.pid = self.popen.pid

    def wait_ready(self, timeout: float = 60.0):
        t0 = time.monotonic()
        assert wait_line(self.popen, "ready", timeout), \
            (f"peer not ready after {time.monotonic() - t0:.1f} s (exit code "
             f"{self.popen.poll()}): {self.err_path.read_text()}")
        return self

    def kill(self, sig=9):
        if self.popen.poll() is None:
            os.kill(self.pid, sig)
        self.popen.wait(30)

    def close(self):
        if self.popen.poll() is None:
            self.popen.kill()
        self.popen.wait(30)
        self.err.close()


def wait_line(popen, text: str, timeout: float) -> Optional[str]:
    """Read popen's stdout until a line containing text (None at EOF or after timeout)."""
    deadline = time.monotonic() + timeout
    buf = ""
    fd = popen.stdout.fileno()
    while time.monotonic() < deadline:
        r, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
        if not r:
            break
        chunk = os.read(fd, 4096).decode()
        if not chunk:
            break
        buf += chunk
        for line in buf.splitlines():
            if text in line:
                return line
    return None


def rss_kib(pid: int) -> int:
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise AssertionError(f"no VmRSS for {pid}")


class RssWatch:
    """The resident memory of a process, read every `period` seconds by a thread until the
    process ends (a zombie has no VmRSS): `last` is the latest reading taken while it lived,
    `last_time` when it was taken (time.time()).
    A node exits soon after its episode ends, which a test watching through DDS may see
    only later on a loaded machine: a single reading taken then finds no process."""

    def __init__(self, pid: int, period: float = 0.02):
        self.pid, self.period = pid, period
        self.last: Optional[int] = None
        self.last_time: Optional[float] = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        while not self._stop.is_set():
            try:
                self.last, self.last_time = rss_kib(self.pid), time.time()
            except (OSError, AssertionError):       # gone (a zombie has no VmRSS)
                return
            self._stop.wait(self.period)

    def wait_end(self, timeout: float) -> Optional[int]:
        """The last reading, once the process has ended (before it is reaped: its pid is not
        reused while this reads), or None if it did not end within timeout."""
        self._thread.join(timeout)
        if self._thread.is_alive():
            self._stop.set()
            return None
        return self.last


def flock_holders(path) -> List[int]:
    """PIDs that took the flock(2) locks now held on path (/proc/locks). A lock belongs to
    its open file: after its taker died, children that inherited the descriptor still hold
    it, listed under the taker's PID; another process's lock on the same file is listed
    under that process's PID."""
    ino = os.stat(path).st_ino
    out = []
    with open("/proc/locks") as f:
        for line in f:
            fields = line.split()        # 1: FLOCK ADVISORY WRITE <pid> <maj:min:inode> 0 EOF
            if len(fields) > 5 and fields[1] == "FLOCK" \
                    and int(fields[5].rsplit(":", 1)[1]) == ino:
                out.append(int(fields[4]))
    return out


EXIT_AFTER_END = 2.0      # [s] issue 9: every node exits this soon after its episode's end


def exit_after_final(sim, proc) -> float:
    """Seconds from the monitor's receipt of the final status to proc's exit."""
    mon = sim.mon
    assert mon.wait_for(lambda: mon.final is not None, 120), sim.log("plant")
    t_final = time.monotonic()
    rc = proc.wait(60)
    assert rc is not None, f"{proc.name} did not exit"
    return time.monotonic() - t_final


def bringup(args: List[str], environ: Optional[dict] = None, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "tslip_vp.cli", "run", *args],
                            env=environ or env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def table_rows(out: str) -> List[str]:
    """The per-step rows bringup printed (between its header and the final status)."""
    lines = out.splitlines()
    head = next(i for i, l in enumerate(lines) if l.strip().startswith("step"))
    rows = []
    for line in lines[head + 1:]:
        if not line.strip():
            break
        rows.append(line)
    return rows


def reference_rows(path) -> List[str]:
    """The rows of the same table for the in-process engine run of a scenario file."""
    from tslip_vp.analysis.table import row
    from ros_harness import reference
    return [row(r) for r in reference(path).results]
