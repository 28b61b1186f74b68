"""Issue 9, items 4 and 8: strangers' commands and floods of them, over real DDS.

Outside publishers are separate processes (test/dds_peer.py). The plant binds the
controller whose touch-down command for tick 0 of its run arrives first; anything else is
a stranger's: refused with cause STRANGER, counted, published and logged rate-limited, and
the run is bit-identical to the in-process engine's."""
import pytest

from identity_harness import Peer, RssWatch, rss_kib
from ros_harness import LEVEL, Sim, assert_bit_equal, reference, scenario


# the plant starts once the peer's state reader and the monitor's refusal reader are there
WAIT_FOR_PEER = {"transport.wait_for": ["state:3", "contact:2", "step_summary:1",
                                        "command_refusals:1"]}


def _logs(sim) -> str:
    """The plant's and the controller's logs, for a failure's message (the plant's refusals
    of a flood are rate-limited: a few dozen lines), once both have exited (each ends on
    the final status; its last line says how) or 10 s have passed."""
    for proc in (sim.plant, sim.controller):
        proc.wait(10)
    return (f"\n--- plant:\n{sim.log('plant')[-6000:]}\n--- controller:\n"
            f"{sim.log('controller')[-6000:]}")


def _refusals(mon):
    with mon.cond:
        return list(mon.refusals)


def test_a_strangers_future_tick_command_is_refused_and_the_run_is_untouched(tmp_path):
    from tslip_vp_msgs.msg import CommandRefusal
    from tslip_vp.ros.topics import new_id
    path = scenario(tmp_path, "stranger", n_steps=5, terrain=LEVEL)
    ref = reference(path)
    target = len(ref.states) - 200             # a tick the plant reaches near the end
    # the plant waits for the stranger's state reader too: its command arrives long before
    # the plant gets to `target`
    with Sim(tmp_path, path, "stranger",
             plant_params=WAIT_FOR_PEER) as sim:
        cid = new_id()
        # a second controller answering this run (its run_id, its own controller_id), and a
        # `ros2 topic pub` with no identity: valid torques far from the controller's
        peer = Peer("stranger", sim.ns, "--run-id", sim.run_id, "--controller-id", cid,
                    "--tick", target, "--torque", 30.0, tmp=tmp_path)
        try:
            peer.wait_ready()
            final = sim.wait_final(120)
            assert final.status == "completed", (final.reason, _logs(sim))
            assert_bit_equal(sim, ref)
            got = _refusals(sim.mon)
            mine = [r for r in got if r.tick in (target, target + 1)]
            assert len(mine) == 2, [(r.tick, r.cause, r.reason) for r in got]
            assert all(r.cause == CommandRefusal.STRANGER and r.command == r.HIP_TORQUE
                       for r in mine)
            assert all(r.plant_tick < r.tick for r in mine)      # they were future commands
            assert {r.controller_id for r in mine} == {cid, 0}
            assert "not the bound controller" in mine[0].reason
            assert "is not this plant's run" in mine[1].reason
            assert final.commands_foreign == 2 and final.commands_refused == 0
            assert final.controller_id != 0 and final.controller_id != cid
        finally:
            peer.close()


@pytest.mark.parametrize("kind,filters", [("valid", False), ("nan", False), ("valid", True)])
def test_a_flood_of_10k_commands_per_second_leaves_the_run_bit_identical(tmp_path, kind,
                                                                         filters):
    """valid: finite torques for the next ticks from a second controller of this run; nan:
    NaN torques for the current tick with no identity. Either way the run completes, equal to
    the engine's in every float, the plant's memory stays bounded, the refusals are counted
    one by one and published rate-limited; with transport.dds_filters or without."""
    from tslip_vp.ros.topics import new_id
    path = scenario(tmp_path, f"flood_{kind}", n_steps=6, terrain=LEVEL)
    ref = reference(path)
    opt = {"transport.dds_filters": filters}
    with Sim(tmp_path, path, f"flood_{kind}", plant_params=dict(WAIT_FOR_PEER, **opt),
             controller_params=opt) as sim:
        # with the filters the plant has a second hip torque reader, for the strangers'
        peer = Peer("flood", sim.ns, "--kind", kind, "--rate", 10000, "--run-id",
                    sim.run_id if kind == "valid" else 0, "--controller-id",
                    new_id() if kind == "valid" else 0, "--readers", 2 if filters else 1,
                    tmp=tmp_path)
        try:
            peer.wait_ready()
            mon = sim.mon
            # (or the end, if it came first: a plant that gave up says why at once)
            mon.wait_for(lambda: len(mon.states) > 300 or mon.final is not None, 60)
            assert len(mon.states) > 300, (mon.final and mon.final.reason, _logs(sim))
            rss0 = rss_kib(sim.plant.pid)
            # the last reading before the plant exits (the flood lasts until then): a reading
            # taken once the monitor has seen the end may find no plant on a loaded machine
            watch = RssWatch(sim.plant.pid)
            final = sim.wait_final(120)
            rss1 = watch.wait_end(30)
            assert rss1 is not None, "the plant did not exit after its episode"
            # the plant refuses (and rate-limits) from its start, before tick 0 too: the flood
            # begins while it waits for its peers (final.wall_time counts from tick 0)
            life = watch.last_time - final.start_time
            assert final.status == "completed", (final.reason, _logs(sim))
            assert_bit_equal(sim, ref)
            got = _refusals(mon)
            assert final.commands_foreign > 1000, final.commands_foreign
            # rate-limited: a burst of 20, then 10 per second; every refusal accounted for
            assert len(got) <= 20 + 10 * (life + 1), (len(got), life, final.wall_time)
            assert sum(1 + r.suppressed for r in got) <= final.commands_foreign
            assert len(sim.log("plant").splitlines()) < 40 + 2 * life
            # memory: nothing of the flood is kept
            assert rss1 - rss0 < 4096, (rss0, rss1)
            print(f"flood {kind}{' (DDS filters)' if filters else ''}: "
                  f"{final.commands_foreign} refused in {final.wall_time:.2f} s "
                  f"({final.ticks / final.wall_time:.0f} ticks/s), RSS {rss0} -> {rss1} KiB")
        finally:
            peer.close()
