"""A drop only the plant's terrain knows, over real DDS: the controller perceives it in the
APEX event and its TouchdownCommand for that step carries the offsets computed from the
perceived ground change; the lockstep run equals the in-process engine bit for bit."""
import dataclasses
import math
import threading

import pytest

from ros_harness import Sim, assert_bit_equal, reference, scenario

from tslip_vp.config import load_scenario
from tslip_vp.core.engine import Engine
from tslip_vp.core.params import offset_value

DROP_STEP, DROP = 5, -0.15        # not the step (3) nor the height (20 cm) it was tuned at


class Commands:
    """Every TouchdownCommand the controller publishes, in a node of the monitor's context."""

    def __init__(self, sim: Sim):
        from tslip_vp_msgs.msg import TouchdownCommand
        from rclpy.node import Node
        from tslip_vp.ros import topics as T
        self.got, self.cond = [], threading.Condition()
        self.node = sim.spin.add(Node("test_touchdowns", namespace=sim.ns, context=sim.spin.context))
        self.node.create_subscription(TouchdownCommand, T.TOUCHDOWN, self._cb, T.COMMAND_QOS)

    def _cb(self, m):
        with self.cond:
            self.got.append(m)
            self.cond.notify_all()

    def wait(self, n, timeout=30.0):
        with self.cond:
            return self.cond.wait_for(lambda: len(self.got) >= n, timeout)


def test_a_drop_only_the_terrain_knows_gets_its_offsets_over_dds(tmp_path):
    heights = [0.0] * DROP_STEP + [DROP]
    n_steps = DROP_STEP + 3
    path = scenario(tmp_path, "perceived", n_steps=n_steps,
                    terrain={"kind": "sequence", "heights": tuple(heights)})
    sc = load_scenario(path)
    cp = sc.controller
    assert not hasattr(cp, "i_sd")
    assert any(cp.r_vp_offset) and any(cp.theta_vp_offset)
    ref = reference(path)
    assert ref.summary.status == "completed"
    # the same run with the offsets off: identical up to the drop's apex, so at that apex
    # the difference is the offset functions at the perceived dy
    zero = (0.0, 0.0, 0.0)
    law = Engine(dataclasses.replace(sc, controller=dataclasses.replace(
        cp, r_vp_offset=zero, theta_vp_offset=zero, theta_td_offset=zero))).run()
    dy = DROP - 0.0
    sign = math.copysign(1.0, cp.r_vp)
    expect = (law[DROP_STEP].theta_td + offset_value(cp.theta_td_offset, dy),
              sign * (abs(law[DROP_STEP].r_vp) + offset_value(cp.r_vp_offset, dy)),
              law[DROP_STEP].theta_vp + offset_value(cp.theta_vp_offset, dy))

    # the controller waits for two touchdown subscribers: the plant and this test
    with Sim(tmp_path, path, "drops", controller_params={
            "transport.wait_for": ["hip_torque:1", "touchdown:2"]}) as sim:
        cmds = Commands(sim)
        final = sim.wait_final()
        assert final.status == "completed", final.reason
        assert_bit_equal(sim, ref)
        assert cmds.wait(n_steps), len(cmds.got)
    by_step = {m.step: m for m in cmds.got}
    # (a command answering the last apex may follow: the controller does not know n_steps)
    assert sorted(by_step)[:n_steps] == list(range(n_steps))
    for r in ref.results:              # each command is the one the plant integrated
        m = by_step[r.step]
        assert (m.theta_td, m.r_vp, m.theta_vp) == (r.theta_td, r.r_vp, r.theta_vp)
    m = by_step[DROP_STEP]
    assert (m.theta_td, m.r_vp, m.theta_vp) == expect
    # the offsets are there at that apex and nowhere before it
    for i in range(DROP_STEP):
        assert (by_step[i].r_vp, by_step[i].theta_vp) == (law[i].r_vp, law[i].theta_vp)
    assert m.r_vp != law[DROP_STEP].r_vp and m.theta_vp != law[DROP_STEP].theta_vp
    # eq. 4b by hand at every apex: the theta_vp offset at the drop's apex and at no other
    res = {r.step: r for r in ref.results}
    for i in range(1, n_steps):
        dy_i = heights[min(i, len(heights) - 1)] - heights[min(i - 1, len(heights) - 1)]
        law_vp = cp.theta_vp + cp.k_theta_vp * (cp.theta_des - res[i - 1].mean_theta_stance)
        assert by_step[i].theta_vp == pytest.approx(
            law_vp + offset_value(cp.theta_vp_offset, dy_i), abs=1e-15), i
    # ... a function of the perceived height: the offset function at 15 cm, not its value at
    # the 20 cm of the default scenario's own drop
    got = abs(m.r_vp) - abs(law[DROP_STEP].r_vp)
    assert got == pytest.approx(offset_value(cp.r_vp_offset, dy), abs=1e-15)
    assert abs(got - offset_value(cp.r_vp_offset, -0.20)) > 1e-3
