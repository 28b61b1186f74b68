"""Realtime mode over real DDS: wall-clock ticks, the last valid command held."""
from ros_harness import LEVEL, Sim, scenario


def test_realtime_runs_to_the_end_and_reports_late_and_missed_commands(tmp_path):
    path = scenario(tmp_path, "rt", n_steps=4, terrain=LEVEL)
    with Sim(tmp_path, path, "realtime", plant_params={"transport.mode": "realtime"}) as sim:
        final = sim.wait_final(60)
        assert final.mode == "realtime"
        assert final.status == "completed", (final.reason, final.commands_late,
                                             final.commands_missing, sim.log("plant")[-2000:])
        assert final.steps == 4
        assert sim.wait_exit(sim.plant) == 0
        # one wall-clock tick per control period: the run took about its simulated time
        assert final.wall_time >= 0.8 * final.sim_time
        # every tick needs a hip torque; the counts add up (on time = received - late)
        assert final.commands_received > 0
        assert final.commands_missing <= final.ticks
        assert final.commands_late <= final.commands_received
        log = sim.log("plant")
        assert "late" in log and "missing" in log
        print(f"realtime: {final.ticks} ticks, {final.commands_late} late, "
              f"{final.commands_missing} missing, {final.commands_refused} refused")
        # states still one per tick, in order
        mon = sim.mon
        assert mon.wait_for(lambda: len(mon.states) == final.ticks + 1, 10)
        assert [s.tick for s in mon.states] == list(range(final.ticks + 1))
