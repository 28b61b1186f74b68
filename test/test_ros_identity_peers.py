"""Issue 9, items 6 and 7: peers that die, and the reasons given.

Every node exits within 2 s of the end of its episode whoever has died: the plant waits at
most 1 s for acknowledgements at the end (readers that died never give them), the suite's
participants have a 2 s lease (a killed controller or plant leaves the graph that fast), and
the controller gives up, saying why, when its plant is missing or gone."""
import contextlib
import re
import signal
import subprocess
import sys
import time

from identity_harness import EXIT_AFTER_END, Peer, exit_after_final
from ros_harness import LEVEL, Sim, assert_bit_equal, env, reference, scenario, unique_ns


@contextlib.contextmanager
def _beside_a_peer(tmp_path, mode: str, n_steps: int, summaries: int):
    """A level run of n_steps whose plant waits for the peer's readers (dds_peer.py MODE: 3
    state and contact readers, `summaries` step_summary ones) besides the test's own, and
    the reference run to compare it with: yields (sim, peer, ref)."""
    path = scenario(tmp_path, mode, n_steps=n_steps, terrain=LEVEL)
    ref = reference(path)
    with Sim(tmp_path, path, mode,
             plant_params={"transport.wait_for": ["state:3", "contact:3",
                                                  f"step_summary:{summaries}"]}) as sim:
        peer = Peer(mode, sim.ns, tmp=tmp_path).wait_ready()
        try:
            yield sim, peer, ref
        finally:
            peer.close()


def test_a_killed_viewer_does_not_slow_the_end(tmp_path):
    """A user's viewer (Fast DDS's default 20 s lease) killed mid-run: its readers stay
    matched, never acknowledge; the run completes and the plant still exits at once."""
    with _beside_a_peer(tmp_path, "viewer", 6, 1) as (sim, viewer, ref):
        mon = sim.mon
        assert mon.wait_for(lambda: len(mon.states) > 200, 60), sim.log("plant")
        viewer.kill(signal.SIGKILL)
        dt = exit_after_final(sim, sim.plant)
        # once (ci6, 1 of 42 runs) "the controller ... left the graph" at the kill: say
        # whether it had died, and what it said
        assert sim.mon.final.status == "completed", \
            (sim.mon.final.reason, f"controller exit {sim.controller.wait(5)}",
             sim.log("controller")[-3000:])
        assert sim.plant.returncode == 0
        assert dt <= EXIT_AFTER_END, f"the plant exited {dt:.2f} s after the end"
        assert_bit_equal(sim, ref)


def test_a_strangers_filtered_readers_that_come_and_go_crash_no_node(tmp_path):
    """A user's content-filtered readers (the filter set at creation, as rclcpp's
    ContentFilterOptions do) of every topic the nodes write, created and destroyed again and
    again while the run goes. Fast DDS 2.14 changes a writer's table of its readers' filters
    on each such discovery without a lock while the writer evaluates it (eProsima/Fast-DDS
    #4878): the plant crashed in publish (-11) in the first runs of this. Every writer of
    the nodes offers a finite liveliness lease (fastdds_profile.xml), with which Fast DDS
    does no writer-side filtering: the run completes, bit-identical, and both nodes exit 0."""
    from rclpy.duration import Infinite
    with _beside_a_peer(tmp_path, "churn", 8, 2) as (sim, churn, ref):
        # the cause, whatever the luck of one run: no writer of theirs filters (once the
        # monitor's graph has all eight: discovery reaches each participant in its time)
        offered = {}

        def writers():
            for topic in ("state", "contact", "clock", "step_summary", "episode_status",
                          "command_refusals", "hip_torque", "touchdown"):
                for info in sim.mon.get_publishers_info_by_topic(f"{sim.ns}/{topic}"):
                    if info.node_name in ("plant", "controller"):
                        offered[(info.node_name, topic)] = \
                            info.qos_profile.liveliness_lease_duration
            return len(offered) == 8
        assert sim.mon.wait_for(writers, 30), sorted(offered)
        infinite = sorted(k for k, lease in offered.items() if lease == Infinite)
        assert not infinite, f"writers with an infinite liveliness lease: {infinite}"
        final = sim.wait_final(120)
        assert (final.status, sim.wait_exit(sim.plant), sim.wait_exit(sim.controller)) \
            == ("completed", 0, 0), (final.reason, sim.log("plant")[-3000:])
        assert_bit_equal(sim, ref)
        assert "churned" in churn.err_path.read_text(), "the readers did not come and go"


def test_a_killed_controller_ends_the_episode_as_controller_lost(tmp_path):
    from tslip_vp_msgs.msg import EpisodeStatus
    path = scenario(tmp_path, "ctrl_lost", n_steps=50, terrain=LEVEL)
    with Sim(tmp_path, path, "ctrl_lost") as sim:
        mon = sim.mon
        assert mon.wait_for(lambda: len(mon.states) > 300, 60), sim.log("plant")
        sim.controller.send_signal(signal.SIGKILL)
        t_kill = time.monotonic()
        dt = exit_after_final(sim, sim.plant)
        final = mon.final
        assert final.cause == EpisodeStatus.CAUSE_CONTROLLER_LOST, final.reason
        assert final.status == "error" and "controller" in final.reason \
            and "left the graph" in final.reason
        assert sim.plant.returncode == 2
        assert dt <= EXIT_AFTER_END, f"the plant exited {dt:.2f} s after its final status"
        # found through the participant lease (2 s), before the 5 s command timeout
        assert time.monotonic() - t_kill < 5.0 + EXIT_AFTER_END


def test_a_killed_plant_ends_the_controller_with_plant_lost(tmp_path):
    path = scenario(tmp_path, "plant_lost", n_steps=50, terrain=LEVEL)
    with Sim(tmp_path, path, "plant_lost") as sim:
        mon = sim.mon
        assert mon.wait_for(lambda: len(mon.states) > 300, 60), sim.log("plant")
        sim.plant.send_signal(signal.SIGKILL)
        t_kill = time.monotonic()
        rc = sim.controller.wait(30)
        waited = time.monotonic() - t_kill
        assert rc == 2, (rc, sim.log("controller"))
        assert "plant lost" in sim.log("controller"), sim.log("controller")
        # the plant's participant lease (2 s) and one look at the graph
        assert waited < 2.0 + EXIT_AFTER_END, waited
        # the log says when DDS received the last state: a lease (2 s) before the decision
        # at least, as the lease counts from the plant's last message
        ago = re.search(r"its last state was received (\d+\.\d+) s ago", sim.log("controller"))
        assert ago and float(ago.group(1)) >= 2.0 - 0.01, sim.log("controller")


def test_a_controller_without_a_plant_times_out_saying_so(tmp_path):
    from tslip_vp.ros.launch import executable, params_file_for, ros_args
    path = scenario(tmp_path, "alone", n_steps=3, terrain=LEVEL)
    ns = unique_ns("alone")
    pf = params_file_for(path, tmp_path, ns, controller={"transport.discovery_timeout": 1.5})
    r = subprocess.run(executable("controller") + ros_args(pf, ns, clock_remap=True), env=env(),
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "no plant" in r.stderr and f"'{ns}'" in r.stderr, r.stderr
    assert "transport.discovery_timeout" in r.stderr
    assert "transport.discovery_timeout = 1.5 s" in r.stderr    # it gave up after 1.5 s


def test_signals_are_named_in_the_final_status(tmp_path):
    from tslip_vp_msgs.msg import EpisodeStatus
    path = scenario(tmp_path, "sig", n_steps=50, terrain=LEVEL)
    for sig, cause in ((signal.SIGINT, EpisodeStatus.CAUSE_SIGINT),
                       (signal.SIGTERM, EpisodeStatus.CAUSE_SIGTERM)):
        with Sim(tmp_path, path, f"sig{int(sig)}") as sim:
            mon = sim.mon
            assert mon.wait_for(lambda: len(mon.states) > 100, 60), sim.log("plant")
            if sig == signal.SIGINT:
                # a node asked where it is (SIGUSR1) says so in its log, and runs on
                where = sim.where(sim.controller)
                assert "most recent call first" in where and "_main" in where, where
                assert sim.controller.poll() is None
            sim.plant.send_signal(sig)
            final = sim.wait_final(20)
            assert final.cause == cause and f"interrupted by {sig.name}" in final.reason, \
                final.reason
            assert sim.wait_exit(sim.plant) == 2
            assert sim.wait_exit(sim.controller) == 0     # it saw its run's final status
