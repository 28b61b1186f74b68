"""Realtime mode over real DDS: wall-clock ticks, the last valid command held."""
from ros_harness import LEVEL, Sim, scenario


def test_realtime_runs_to_the_end_and_reports_late_and_missed_commands(tmp_path):
    # 250 Hz: a 4 ms budget per round trip, so the test does not depend on how busy the
    # two cores are; hold a missing torque for up to 5 ticks
    path = scenario(tmp_path, "rt", n_steps=4, terrain=LEVEL, sim={"control_rate": 250.0})
    with Sim(tmp_path, path, "realtime", plant_params={"transport.mode": "realtime",
                                                       "transport.hold_timeout": 0.02}) as sim:
        final = sim.wait_final(60)
        # the final status is published before the plant logs its summary: read the log
        # once the process has ended
        rc = sim.wait_exit(sim.plant)
        log = sim.log("plant")
        assert final.mode == "realtime" and final.final
        print(f"realtime: {final.status}, {final.ticks} ticks, {final.hip_torques_late} late, "
              f"{final.hip_torques_missing} missing, {final.commands_refused} refused")
        # the end of the episode: its n_steps, unless commands were missed so badly (a
        # starved machine) that the robot fell, which realtime mode must then report
        if final.status != "completed":
            assert final.status == "fall" and final.hip_torques_missing > 0, (final.reason, log)
            assert rc == 1
        else:
            assert final.steps == 4
            assert rc == 0
        # one wall-clock tick per control period: the run took about its simulated time
        assert final.wall_time >= 0.8 * final.sim_time
        assert abs(final.ticks / 250.0 - final.sim_time) < 1e-9
        # the counts are reported and add up
        assert final.commands_received > 0
        assert final.hip_torques_missing <= final.ticks
        assert final.hip_torques_late <= final.commands_received
        assert (f"hip torques: {final.hip_torques_late} late, {final.hip_torques_missing} missing"
                in log)
        assert "latency p50" in log
        # states still one per tick, in order
        mon = sim.mon
        assert mon.wait_for(lambda: len(mon.states) == final.ticks + 1, 10)
        assert [s.tick for s in mon.states] == list(range(final.ticks + 1))
