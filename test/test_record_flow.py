"""The plant's flow control toward its recorder (CONTRACT.md, "Flow control"), with a fake
recorder in this process: a plant told to expect a recorder publishes no State more than
transport.recorder_window ticks ahead of the recorder's progress; progress of another
run does not count; a recorder whose progress stops is declared lost after
transport.recorder_timeout and the run goes on to its end (real plant and controller
processes over DDS)."""
from ros_harness import LEVEL, Sim, scenario

WINDOW, TIMEOUT, P, RUN = 300, 3.0, 100, 0x5EED


def test_the_plant_keeps_within_the_window_then_declares_a_silent_recorder_lost(tmp_path):
    from tslip_vp_msgs.msg import RecorderProgress
    from tslip_vp.ros import topics as T
    path = scenario(tmp_path, "flow", n_steps=3, terrain=LEVEL)
    with Sim(tmp_path, path, "flow", plant_params={
            "transport.expect_recorder": True, "transport.recorder_window": WINDOW,
            "transport.recorder_timeout": TIMEOUT, "transport.wait_log": 0.5,
            "transport.run_id": RUN}) as sim:
        mon = sim.mon
        progress = mon.create_publisher(RecorderProgress, T.RECORDER_PROGRESS, T.PROGRESS_QOS)
        assert mon.wait_for(lambda: progress.get_subscription_count() > 0, 60), sim.log("plant")
        # a stranger's progress far ahead counts for nothing; ours says state P is written
        progress.publish(RecorderProgress(run_id=RUN + 1, tick=10 ** 9))
        progress.publish(RecorderProgress(run_id=RUN, tick=P))

        def status_with(words):
            return next((s for s in list(mon.statuses) if words in s.reason), None)
        # (a wait at tick WINDOW, had our progress come late, says "written state -1")
        ours = f"waiting for the recorder: it has written state {P},"
        assert mon.wait_for(lambda: status_with(ours), 30), sim.log("plant")
        waiting = status_with(ours)
        # it waits to publish state P + WINDOW + 1: states 0 .. P + WINDOW are out
        assert waiting.status == "waiting" and waiting.ticks == P + WINDOW + 1, waiting
        assert waiting.run_id == RUN
        # no new progress: lost after the timeout, at that same tick; the run goes on
        assert mon.wait_for(lambda: status_with("it is lost"), 30), sim.log("plant")
        lost = status_with("it is lost")
        assert lost.ticks == P + WINDOW + 1 and "transport.recorder_timeout" in lost.reason
        final = sim.wait_final(60)
        assert final.status == "completed" and final.steps == 3, final.reason
        assert mon.wait_for(lambda: len(mon.states) == final.ticks + 1, 10)
        assert [s.tick for s in mon.states] == list(range(final.ticks + 1))
        assert sim.wait_exit(sim.plant) == 0
        assert "the recorder made no progress for 3 s" in sim.log("plant")
