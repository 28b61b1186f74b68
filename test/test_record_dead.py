"""kill -9 of the recorder during `./tslip-vp run --record` (RECORDING.md, "A recorder that
dies"): bringup says so within 2 s; the run goes on unrecorded to its end (the stream
writers are KEEP_LAST, so the dead reader stalls nothing, and the plant's flow control
declares the recorder lost after transport.recorder_timeout); at the end bringup repairs
the bag in place and says what it holds, exit status 2. rosbags reads the repaired bag,
with every message the recorder had flushed before the kill; the bag as the kill left it
has a metadata.yaml that claims no more than an independent reader gets out of its .mcap."""
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

import record_harness as H

NS = H.unique_ns("rec_dead")
# ~5.7k ticks: the kill comes after 1500 flushed states, when the plant is at most
# transport.recorder_window (1000) ticks ahead of what was written; thousands are left
STEPS = 16


def recorder_pid(parent: int):
    for pid in os.listdir("/proc"):
        try:
            with open(f"/proc/{pid}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().split(b"\0")
        except (OSError, ValueError, IndexError):
            continue
        if ppid == parent and any(c.endswith((b"/recorder", b"recorder_node")) for c in cmd):
            return int(pid)
    return None


def alive(pid: int) -> bool:
    """pid runs (a zombie, killed and not yet reaped by bringup, does not)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_a_killed_recorder_is_reported_the_run_goes_on_and_the_bag_is_repaired(tmp_path):
    import dataclasses
    from tslip_vp.config import write_scenario
    path = write_scenario(dataclasses.replace(H.short_scenario(), n_steps=STEPS), tmp_path / "sc.yaml")
    bag = tmp_path / "run"
    p = subprocess.Popen([sys.executable, "-m", "tslip_vp.cli", "run", str(path), "--record",
                          str(bag), "--namespace", NS, "--quiet"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=H.dds_env())
    err = []                              # (time taken, line) of bringup's stderr

    def read_err():
        for line in p.stderr:
            err.append((time.monotonic(), line))
    reader = threading.Thread(target=read_err, daemon=True)
    reader.start()
    try:
        # mid-run: the recorder has flushed a good part of the run
        H.wait_until(lambda: H.flushed_count(bag, f"{NS}/state") >= 1500, 120,
                     "the recorder flushing 1500 states")
        rec = recorder_pid(p.pid)
        assert rec is not None
        os.kill(rec, signal.SIGKILL)
        t_kill = time.monotonic()
        H.wait_until(lambda: not alive(rec), 10, "the recorder dying")
        # the bag as the kill left it (bringup repairs it in place at the end of the run)
        shutil.copytree(bag, tmp_path / "crash")
        out = p.stdout.read()
        rc = p.wait(120)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    reader.join(10)
    text = "".join(line for _, line in err)
    said = [(t, line) for t, line in err if "the recorder was killed (SIGKILL)" in line]
    assert said, out + text
    assert said[0][0] - t_kill < 2.0, said          # bringup noticed at once
    assert "the run goes on unrecorded" in said[0][1]
    # the run went on to its end, never stalled on the dead reader
    assert f"completed after {STEPS} steps" in out, out + text
    assert rc == 2, out + text                       # the recording is not the whole run
    # the plant declared it lost after transport.recorder_timeout (shown with the nodes'
    # last output: rc 2) and went on
    assert "the recorder made no progress for 2 s" in text and "it is lost" in text, text
    assert "RECOVERED" in out and "the rest of the run is not recorded" in out, out
    # repaired in place: a complete bag rosbags reads, holding what was flushed before the kill
    got, _ = H.read_rosbags(bag)
    ticks = [m.tick for _, m in got[f"{NS}/state"]]
    assert ticks == list(range(len(ticks))), "states missing in the recovered part"
    # the crash-left metadata.yaml (the last flush) claims no more than an independent
    # reader gets out of the .mcap, and the repaired bag holds all of that
    claimed = H.metadata_counts(tmp_path / "crash")
    readable = H.stream_counts(tmp_path / "crash" / "run_0.mcap")
    assert claimed[f"{NS}/state"] >= 1500
    assert all(n <= readable[t] for t, n in claimed.items()), (claimed, readable)
    assert {t: len(v) for t, v in got.items() if v} == dict(readable), (got.keys(), readable)
    final = int(out.split(" ticks in ")[0].rsplit(" ", 1)[1])
    assert len(ticks) < final + 1                    # (the tail after the kill is not in it)
    assert f"{len(ticks)} of {final + 1} states" in out
    assert H.flushed_count(bag, f"{NS}/state") == len(ticks)   # metadata.yaml: the bag as is
