"""The bringup (./tslip-vp run): plant and controller processes, the per-step table, exit
status, and a clean stop on Ctrl-C with no orphan processes."""
import os
import queue
import signal
import subprocess
import sys
import threading
import time

from ros_harness import LEVEL, alive, children_of, env, scenario, unique_ns


def _bringup(args, **kw):
    return subprocess.Popen([sys.executable, "-m", "tslip_vp.cli", "run", *args], env=env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, **kw)


class Lines:
    """A process's stdout and stderr read by threads: lines with a deadline, never a read
    that can block the test."""

    def __init__(self, p):
        self.p, self.queue, self.out, self.err = p, queue.Queue(), [], []
        self.threads = [threading.Thread(target=self._pump, args=(s, k), daemon=True)
                        for s, k in ((p.stdout, self.out), (p.stderr, self.err))]
        for t in self.threads:
            t.start()

    def _pump(self, stream, keep):
        for line in stream:
            keep.append(line)
            if keep is self.out:
                self.queue.put(line)
        if keep is self.out:
            self.queue.put(None)

    def next_line(self, deadline):
        """The next stdout line, '' at the end of the stream; fails at the deadline."""
        try:
            line = self.queue.get(timeout=max(0.0, deadline - time.monotonic()))
        except queue.Empty:
            raise AssertionError(f"no output line in time; so far: {''.join(self.out)}"
                                 f"{''.join(self.err)}") from None
        return line or ""

    def finish(self, timeout):
        """Wait for the exit and both streams' ends; (stdout, stderr)."""
        try:
            self.p.wait(timeout)
        except subprocess.TimeoutExpired:
            for pid in [*children_of(self.p.pid), self.p.pid]:   # nodes: sessions of their own
                try:
                    os.killpg(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            self.p.wait()
            raise AssertionError(f"did not exit within {timeout} s: {''.join(self.out)}"
                                 f"{''.join(self.err)}") from None
        for t in self.threads:
            t.join(10)
        return "".join(self.out), "".join(self.err)


def test_bringup_runs_a_scenario_and_prints_the_table(tmp_path):
    path = scenario(tmp_path, "bring", n_steps=20, terrain=LEVEL)
    p = _bringup([str(path), "--steps", "3", "--namespace", unique_ns("bring_ok"), "--quiet"])
    out, err = Lines(p).finish(120)
    assert p.returncode == 0, out + err
    lines = out.splitlines()
    head = next(i for i, l in enumerate(lines) if l.strip().startswith("step"))
    rows = lines[head + 1:head + 4]
    assert [int(r.split()[0]) for r in rows] == [0, 1, 2]
    assert "completed after 3 steps" in out
    assert "ROS_DOMAIN_ID=" in out


def test_bringup_returns_1_on_a_fall(tmp_path):
    # a narrow pitch window: the trunk leaves it in the first step
    path = scenario(tmp_path, "fall", n_steps=5, terrain=LEVEL,
                    sim={"theta_min": 1.40, "theta_max": 1.47})
    p = _bringup([str(path), "--namespace", unique_ns("bring_fall"), "--quiet"])
    out, err = Lines(p).finish(120)
    assert p.returncode == 1, out + err
    assert "INVALID" in out and "fall: pitch" in out


def test_bringup_stops_cleanly_on_ctrl_c_without_orphans(tmp_path):
    path = scenario(tmp_path, "long", n_steps=200, terrain=LEVEL)
    p = _bringup([str(path), "--namespace", unique_ns("bring_int")])
    lines = Lines(p)
    # wait for the first table row: both nodes run
    deadline = time.monotonic() + 120
    header_seen = False
    while True:
        line = lines.next_line(deadline)
        assert line, "the run ended before its first table row"
        if line.strip().startswith("step"):
            header_seen = True
        elif header_seen and line.split() and line.split()[0].isdigit():
            break
    kids = children_of(p.pid)
    assert len(kids) >= 2, kids            # plant and controller
    p.send_signal(signal.SIGINT)
    out, err = lines.finish(60)
    assert p.returncode == 2, (p.returncode, out, err)
    assert "SIGINT" in err
    deadline = time.monotonic() + 10
    while any(alive(k) for k in kids) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(alive(k) for k in kids), [k for k in kids if alive(k)]
    assert "interrupted" in out            # the plant's final status says why


def test_bringup_stops_the_plant_when_the_controller_fails_to_start(tmp_path):
    # a controller-only setting the scenario loader does not check: the controller node
    # does; the plant would wait 10 minutes for it, so the run ends only if bringup stops it
    path = scenario(tmp_path, "badctrl", n_steps=3, terrain=LEVEL,
                    extra_controller={"transport": {"plant_timeout": -1.0}},
                    extra_plant={"transport": {"discovery_timeout": 600.0}})
    p = _bringup([str(path), "--namespace", unique_ns("bring_bad"), "--quiet"])
    out, err = Lines(p).finish(120)
    assert p.returncode == 2, (out, err)
    assert "the controller exited with status 2" in err and "stopping the plant" in err
    assert "'transport.plant_timeout'" in err       # its own message, shown despite --quiet
    # the plant's final status (interrupted), unless it was stopped before it and the
    # controller had discovered each other
    assert "interrupted" in out or "without a final status" in out
