"""Faults over real DDS: a dead controller, refused commands, invalid parameters."""
import math
import re
import signal
import subprocess
import sys
import time

import pytest

from ros_harness import DOMAIN_ID, LEVEL, Sim, env, scenario


def long_lease_profile(path):
    """The suite's Fast DDS profile with a 60 s participant lease (a participant that stays in
    the graph for 60 s after it stopped announcing itself): its other settings (user
    traffic off shared memory, the writers' liveliness) as every node has them. A profile
    with only the lease let the SIGKILLed controller announce a shared-memory port, which
    could hold each of the plant's sends to it ~1 s (CONTRACT.md, "Shared memory, and a
    SIGKILLed peer") for the whole minute."""
    from tslip_vp.ros.common import DDS_PROFILE
    xml = DDS_PROFILE.read_text()
    lease = "<leaseDuration><sec>2</sec><nanosec>0</nanosec></leaseDuration>"
    assert xml.count(lease) == 1, "the suite profile's participant lease moved"
    path.write_text(xml.replace(lease, lease.replace("<sec>2</sec>", "<sec>60</sec>")))
    return path


def test_controller_killed_plant_reports_timeout_and_stops_integrating(tmp_path):
    """The command timeout, not the controller's departure: the killed controller announced
    a 60 s participant lease, so it stays in the plant's graph well past the 1.5 s timeout
    however late the plant's checks run (with the suite's 2 s lease the plant may see it
    leave first on a loaded machine and end with 'controller lost',
    test_ros_identity_peers.py)."""
    path = scenario(tmp_path, "kill", n_steps=50, terrain=LEVEL)
    profile = long_lease_profile(tmp_path / "long_lease.xml")
    with Sim(tmp_path, path, "kill", plant_params={"transport.command_timeout": 1.5,
                                                   "transport.wait_log": 0.3},
             controller_env={"FASTRTPS_DEFAULT_PROFILES_FILE": str(profile)}) as sim:
        mon = sim.mon
        assert mon.wait_for(lambda: len(mon.states) > 300, 60), sim.log("plant")
        sim.controller.send_signal(signal.SIGKILL)
        assert sim.controller.wait(10) is not None
        # the plant says it is waiting, then ends the episode with an error
        assert mon.wait_for(lambda: any(s.status == "waiting" for s in mon.statuses), 10)
        final = sim.wait_final(20)
        assert final.status == "error" and final.code == 6
        assert "no valid command" in final.reason and "waited for " in final.reason
        assert sim.wait_exit(sim.plant) == 2
        waiting = [s for s in mon.statuses if s.status == "waiting"][-1]
        with mon.cond:
            last_tick = mon.states[-1].tick
        # no tick integrated while it waited: the last state is the tick it waited on
        assert waiting.ticks == final.ticks == last_tick
        # the command of that tick: its hip torque, or, when the kill fell between an apex
        # tick's hip torque (answered at once) and its touch-down command (sent once the
        # APEX event is in), that step's touch-down command (once in the queue, 14:08)
        what = final.reason.split("waited for ", 1)[1]
        assert (what == f"the hip torque command for tick {last_tick}"
                or re.fullmatch(rf"the touch-down command for step \d+ \(tick {last_tick}\)", what)), what
        assert f"waiting for {what}" in sim.log("plant")


def test_sigterm_ends_the_episode_with_a_final_status(tmp_path):
    path = scenario(tmp_path, "term", n_steps=50, terrain=LEVEL)
    with Sim(tmp_path, path, "term") as sim:
        mon = sim.mon
        assert mon.wait_for(lambda: len(mon.states) > 200, 60), sim.log("plant")
        sim.plant.send_signal(signal.SIGTERM)
        final = sim.wait_final(20)
        assert final.status == "error" and "interrupted by SIGTERM" in final.reason
        assert sim.wait_exit(sim.plant) == 2
        assert sim.wait_exit(sim.controller) == 0   # it saw the final status and left


class FakeController:
    """Answers as a controller would, but with the torques the test chooses (it carries the
    run's identity: the plant binds it with its first valid touch-down command)."""

    def __init__(self, sim, scenario_path):
        from tslip_vp.ros.topics import new_id
        self.run_id, self.controller_id = sim.run_id, new_id()
        from tslip_vp_msgs.msg import HipTorqueCommand, TouchdownCommand
        from tslip_vp.config import load_scenario
        from tslip_vp.core.engine import Controller, Plant
        from tslip_vp.ros import topics as T
        sc = load_scenario(scenario_path)
        p = Plant.from_scenario(sc)
        self.command = Controller(sc.controller, sc.model.d_hip, p.observation(), sc.model.c).command
        node = sim.mon
        self.hip = node.create_publisher(HipTorqueCommand, T.HIP_TORQUE, T.COMMAND_QOS)
        self.td = node.create_publisher(TouchdownCommand, T.TOUCHDOWN, T.COMMAND_QOS)
        # the plant waits for these publishers; wait until they see the plant as well
        assert node.wait_for(lambda: self.hip.get_subscription_count() > 0
                             and self.td.get_subscription_count() > 0, 30)

    def touchdown(self, tick):
        from tslip_vp.ros.convert import command_to_touchdown
        self.td.publish(command_to_touchdown(self.command, tick, None, self.run_id,
                                             self.controller_id))

    def torque(self, tick, tau):
        from tslip_vp.ros.convert import hip_torque_msg
        self.hip.publish(hip_torque_msg(tick, tau, None, self.run_id, self.controller_id))


def test_nan_inf_and_over_limit_torques_are_refused_never_integrated(tmp_path):
    path = scenario(tmp_path, "nan", n_steps=4, terrain=LEVEL)
    with Sim(tmp_path, path, "nan", controller=False,
             plant_params={"transport.command_timeout": 2.0}) as sim:
        mon = sim.mon
        fake = FakeController(sim, path)
        assert mon.wait_for(lambda: len(mon.states) == 1, 30), sim.log("plant")
        fake.touchdown(0)
        for i, bad in enumerate([math.nan, math.inf, -math.inf, 1e9]):
            fake.torque(0, bad)
            assert mon.wait_for(lambda: len(mon.refusals) == i + 1, 10)
        reasons = [r.reason for r in mon.refusals]
        assert "not finite" in reasons[0] and "not finite" in reasons[1]
        assert "exceeds the limit" in reasons[3]
        assert all(r.command == r.HIP_TORQUE and r.tick == 0 and r.plant_tick == 0
                   for r in mon.refusals)
        assert len(mon.states) == 1          # still at tick 0: nothing integrated
        fake.torque(0, 0.0)                  # a valid answer: tick 0 is integrated
        assert mon.wait_for(lambda: len(mon.states) == 2, 10)
        assert mon.states[1].tick == 1
        # then silence: the plant waits up to the timeout and ends with an error
        final = sim.wait_final(20)
        assert final.status == "error" and final.commands_refused == 4 and final.ticks == 1
        assert sim.wait_exit(sim.plant) == 2
        assert "refused hip torque command for tick 0" in sim.log("plant")


def test_invalid_touchdown_command_is_refused(tmp_path):
    from tslip_vp.ros.convert import command_to_touchdown
    import dataclasses
    path = scenario(tmp_path, "badtd", n_steps=4, terrain=LEVEL)
    with Sim(tmp_path, path, "badtd", controller=False,
             plant_params={"transport.command_timeout": 1.0}) as sim:
        mon = sim.mon
        fake = FakeController(sim, path)
        assert mon.wait_for(lambda: len(mon.states) == 1, 30)
        bad = [dataclasses.replace(fake.command, theta_td=math.nan),
               dataclasses.replace(fake.command, step=3),
               dataclasses.replace(fake.command, r_vp=0.0)]
        for c in bad:
            fake.td.publish(command_to_touchdown(c, 0, None, fake.run_id, fake.controller_id))
        fake.torque(0, 0.0)
        assert mon.wait_for(lambda: len(mon.refusals) == 3, 10)
        assert [r.command for r in mon.refusals] == [1, 1, 1]
        assert "not finite" in mon.refusals[0].reason
        assert "for step 3" in mon.refusals[1].reason
        final = sim.wait_final(20)
        assert final.status == "error" and final.ticks == 0
        assert "touch-down command for step 0" in final.reason


def _run_node(tmp_path, exe, params: dict, namespace="bad"):
    from ros_harness import unique_ns
    namespace = unique_ns(namespace)
    from tslip_vp.ros.launch import executable, params_file_for, ros_args
    path = scenario(tmp_path, "base", n_steps=3, terrain=LEVEL)
    section = {"plant": params} if exe == "plant" else {"controller": params}
    pf = params_file_for(path, tmp_path, namespace, **section)
    return subprocess.run(executable(exe) + ros_args(pf, namespace), env=env(),
                          capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("exe,params,name", [
    ("plant", {"sim.tau_max": -5.0}, "sim.tau_max"),
    ("plant", {"terrain.kind": "cliff"}, "terrain.kind"),
    ("plant", {"transport.mode": "sometimes"}, "transport.mode"),
    ("plant", {"sim.bogus": 1.0}, "sim.bogus"),
    ("controller", {"r_vp": 0.0}, "r_vp"),
])
def test_invalid_parameter_stops_the_node_naming_it(tmp_path, exe, params, name):
    r = _run_node(tmp_path, exe, params)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert f"'{name}'" in r.stderr, r.stderr


def test_invalid_model_parameter_in_shared_section(tmp_path):
    import yaml
    from tslip_vp.ros.launch import executable, ros_args
    path = scenario(tmp_path, "shared", n_steps=3, terrain=LEVEL)
    doc = yaml.safe_load(path.read_text())
    doc["/**"]["ros__parameters"]["model"]["c"] = -1.0
    path.write_text(yaml.safe_dump(doc))
    for exe in ("plant", "controller"):
        r = subprocess.run(executable(exe) + ros_args(path), env=env(), capture_output=True,
                           text=True, timeout=60)
        assert r.returncode == 2 and "'model.c'" in r.stderr, (exe, r.stderr)


def test_invalid_runtime_parameter_change_is_refused_with_the_reason(tmp_path):
    from rclpy.parameter import Parameter
    from rclpy.parameter_client import AsyncParameterClient
    path = scenario(tmp_path, "rt", n_steps=3, terrain=LEVEL)
    with Sim(tmp_path, path, "rtparam", controller=False) as sim:
        client = AsyncParameterClient(sim.mon, f"{sim.ns}/plant")
        assert client.wait_for_services(30)

        def set_(name, value):
            fut = client.set_parameters([Parameter(name, value=value)])
            assert sim.mon.wait_for(fut.done, 10)
            return fut.result().results[0]

        r = set_("model.c", -1.0)
        assert not r.successful and "'model.c'" in r.reason and ">= 0" in r.reason
        r = set_("transport.command_timeout", 0.0)
        assert not r.successful and "transport.command_timeout" in r.reason
        r = set_("sim.mode", "continuous")
        assert not r.successful and "sampled" in r.reason
        r = set_("model.c", 500.0)          # valid, and the episode has not started yet
        assert r.successful
        fut = client.get_parameters(["model.c"])
        assert sim.mon.wait_for(fut.done, 10)
        assert fut.result().values[0].double_value == 500.0
