"""The whole bringup records to a bag (./tslip-vp run --record): plant, controller and
recorder as processes; every message the nodes published is in the bag (counted against
the plant's final status and tick indices), rosbags deserializes all of it, and bringup's
report beside it has the table and the figures."""
import json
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
    commands = len(got[f"{ns}/hip_torque"]) + len(got[f"{ns}/touchdown"])
    assert commands >= final.commands_received and final.commands_refused == 0
    torque_ticks = [m.tick for _, m in got[f"{ns}/hip_torque"]]
    assert torque_ticks[:final.ticks] == list(range(final.ticks))   # an answer to every tick
    assert [m.step for _, m in got[f"{ns}/touchdown"]][:5] == list(range(5))
    for topic, rows in got.items():                  # log time = the simulation-time stamp
        assert all(t == H.stamp_ns(m) for t, m in rows if H.stamp_ns(m) is not None), topic
    assert got[f"{ns}/markers"], "the markers node runs with --record and is recorded"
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
