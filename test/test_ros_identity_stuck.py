"""Issue 9, item 5: a reader that never spins cannot stall the plant (its writers keep a
bounded history and never wait for a reader outside the run: CONTRACT.md, "Flow control")."""
from identity_harness import EXIT_AFTER_END, Peer, exit_after_final
from ros_harness import LEVEL, Sim, assert_bit_equal, reference, scenario


def test_a_reader_that_never_spins_cannot_stall_the_plant(tmp_path):
    """A subscriber on state (and contact, clock) that never takes a message: the plant's
    writers never wait for it, the run completes and the final status is published."""
    # long enough to stall KEEP_ALL writers (the reader takes samples into its own history
    # until that is full, the writer keeps 5000 more): measured, 6.4k states did not, 11.4k did
    path = scenario(tmp_path, "stuck", n_steps=36, terrain=LEVEL)
    ref = reference(path)
    assert len(ref.states) > 11000, len(ref.states)
    with Sim(tmp_path, path, "stuck",
             plant_params={"transport.wait_for": ["state:3", "contact:3",
                                                  "step_summary:1"]}) as sim:
        stuck = Peer("stuck", sim.ns, tmp=tmp_path).wait_ready()
        try:
            dt = exit_after_final(sim, sim.plant)
            assert sim.mon.final.status == "completed", sim.mon.final.reason
            assert dt <= EXIT_AFTER_END, dt
            assert_bit_equal(sim, ref)
        finally:
            stuck.close()
