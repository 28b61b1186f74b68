"""The whole bringup records to a bag (./tslip-vp run --record): plant, controller and
recorder as processes; every message the nodes published is in the bag (counted against
the plant's final status and tick indices), rosbags deserializes all of it, and bringup's
report beside it has the table and the figures."""
import json
import os
import subprocess
import sys


import record_harness as H


def test_bringup_records_everything_the_nodes_published(tmp_path):
    import dataclasses
    from tslip_vp.config import write_scenario
    sc = H.short_scenario(n_steps=4)
    path = write_scenario(dataclasses.replace(sc, terrain=dataclasses.replace(
        sc.terrain, kind="step_down", i_sd=2)), tmp_path / "sc.yaml")
    bag = tmp_path / "run"
    ns = H.unique_ns("rec_bringup")
    p = subprocess.run([sys.executable, "-m", "tslip_vp.cli", "run", str(path), "--record",
                        str(bag), "--namespace", ns, "--quiet"],
                       capture_output=True, text=True, timeout=180, env=H.dds_env())
    assert p.returncode == 0, p.stdout + p.stderr
    # KEEP_LAST writers (no reader can stall the run), lossless by the recorder's progress
    assert keep_last_writers() == ["STREAM_QOS", "COMMAND_QOS", "CLOCK_QOS"]
    lost = recorder_losses(bag)
    assert not lost, lost
    got, types = H.read_rosbags(bag)                 # every message deserialized
    final = got[f"{ns}/episode_status"][-1][1]
    assert final.final and final.status == "completed" and final.steps == 4
    ticks = [m.tick for _, m in got[f"{ns}/state"]]
    assert ticks == list(range(final.ticks + 1))    # every state the plant published, once
    assert len(got[f"{ns}/clock"]) == final.ticks + 1
    assert [m.step for _, m in got[f"{ns}/step_summary"]] == list(range(4))
    assert len(got[f"{ns}/contact"]) == 3 * 4       # touch-down, take-off, apex per step
    # the binding handshake may send the answers to State 0 again (CONTRACT.md): a repeat
    # must equal the first answer field for field; nothing else may repeat
    hips = H.without_tick0_repeats([m for _, m in got[f"{ns}/hip_torque"]])
    tds = H.without_tick0_repeats([m for _, m in got[f"{ns}/touchdown"]])
    assert len(hips) + len(tds) >= final.commands_received and final.commands_refused == 0
    torque_ticks = [m.tick for m in hips]
    assert torque_ticks[:final.ticks] == list(range(final.ticks))   # an answer to every tick
    assert [m.step for m in tds][:5] == list(range(5))
    for topic, rows in got.items():                  # log time = the simulation-time stamp
        assert all(t == H.stamp_ns(m) for t, m in rows if H.stamp_ns(m) is not None), topic
    assert got.get(f"{ns}/markers"), "the markers node runs with --record and is recorded\n" \
        + p.stderr
    # the bringup wrote the table and figures next to the bag
    beside = tmp_path / "run_report"
    assert len(list(beside.glob("*.png"))) == 5         # the figures (test_figures_report)
    assert len((beside / "steps.csv").read_text().splitlines()) == 1 + 4


def recorder_losses(bag):
    """What the recorder found missing (gaps in the writers' sequence numbers)."""
    from mcap.reader import make_reader
    with open(next(bag.glob("*.mcap")), "rb") as f:
        meta = {m.name: m.metadata for m in make_reader(f).iter_metadata()}
    return json.loads(meta["tslip_vp_recorder"]["lost"])


def keep_last_writers():
    """The node suite's QoS profiles (tslip_vp/ros/topics.py) that are KEEP_LAST and deep."""
    from rclpy.qos import HistoryPolicy
    from tslip_vp.ros import topics as T
    return [n for n in ("STREAM_QOS", "COMMAND_QOS", "CLOCK_QOS")
            if getattr(T, n).history == HistoryPolicy.KEEP_LAST]


def test_bringup_says_when_its_markers_node_dies_and_exits_2(tmp_path):
    """A markers node killed (-9) as soon as bringup has started it: bringup says so and
    exits 2 (before tick 0 at once: the plant would otherwise wait for its subscription
    until its discovery timeout; the bag would hold no marker array without a word)."""
    import signal
    import time
    from tslip_vp.config import write_scenario
    bag = tmp_path / "run"
    p = subprocess.Popen([sys.executable, "-m", "tslip_vp.cli", "run",
                          str(write_scenario(H.short_scenario(), tmp_path / "sc.yaml")),
                          "--record", str(bag),
                          "--namespace", H.unique_ns("rec_markers_dead"), "--quiet"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=H.dds_env())
    try:
        deadline = time.monotonic() + 60
        pid = None
        while pid is None and time.monotonic() < deadline and p.poll() is None:
            pid = next((c for c in _children(p.pid) if _is_markers(_cmdline(c))), None)
            time.sleep(0.01)    # polling /proc for the child, not waiting for an outcome
        assert pid is not None, "bringup started no markers node"
        os.kill(pid, signal.SIGKILL)
        out, err = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 2, out + err
    # said by bringup itself (before the run: it stops at once; after tick 0: at the end)
    assert "the markers node was killed (SIGKILL)" in err, err


def _children(pid):
    out = []
    for d in os.listdir("/proc"):
        try:
            with open(f"/proc/{d}/stat") as f:
                if d.isdigit() and int(f.read().rsplit(")", 1)[1].split()[1]) == pid:
                    out.append(int(d))
        except (OSError, IndexError, ValueError):
            pass
    return out


def _cmdline(pid) -> list:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return f.read().decode(errors="replace").split("\0")
    except OSError:
        return []


def _is_markers(argv) -> bool:
    """The markers executable (lib/tslip_vp/markers) or its module, not an argument naming it."""
    return any(a.endswith("/markers") or a == "tslip_vp.ros.markers_node" for a in argv[:3])
