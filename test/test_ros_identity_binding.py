"""The binding handshake (CONTRACT.md, "Binding"): the answers to State 0 reach the plant's
own command readers whatever else was matched first, and their repeats change nothing.

A controller holds its answers until its command writers are matched, but a matched count
does not say whose readers they are: another node's, the plant's strangers' reader of
transport.dds_filters, or a reader Fast DDS re-created when its first content filter was
set. The plant's own reader may match only after the answers went out and, the topics being
volatile, never get them. (The CI failure of test_ros_identity_floods[valid-True], "no valid
command within transport.command_timeout ... the touch-down command for step 0 (tick 0)",
had another cause: the controller's state reader replaced by its first filter, State 0 lost
before any answer; test_ros_identity_filters.py.)
"""
import subprocess
import time

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor

from ros_harness import DOMAIN_ID, LEVEL, env, scenario, unique_ns
from test_ros_order import _cdr, ros  # noqa: F401  (ros: the fixture)


def test_the_plant_ignores_exact_repeats_of_the_answers_to_state_0(ros):  # noqa: F811
    """Repeats before binding, after it and after tick 0 are not counted; a different
    command for tick 0 still is (late)."""
    from tslip_vp.config import load_scenario
    from tslip_vp.core.engine import Controller, Plant
    from tslip_vp.ros.convert import command_to_touchdown, hip_torque_msg
    from tslip_vp.ros.plant_node import PlantNode
    sc = load_scenario(ros)
    cmd = Controller(sc.controller, sc.model.d_hip, Plant.from_scenario(sc).observation(),
                     sc.model.c).command
    node = PlantNode()
    try:
        node.start()
        ids = (node.run_id, 7)
        td, hip = (_cdr(command_to_touchdown(cmd, 0, None, *ids)),
                   _cdr(hip_torque_msg(0, 1.5, None, *ids)))
        node._on_hip(hip)                    # held until its sender is bound ...
        node._on_hip(hip)                    # ... and held again: a repeat
        node._on_touchdown(td)               # binds: the held torque is used, once
        assert node.plant.k == 1 and node.controller_id == 7
        for data in (td, hip, td):           # the handshake's repeats after tick 0
            (node._on_touchdown if data is td else node._on_hip)(data)
        assert (node.n_received, node.n_hip_late, node.n_td_late, node.n_refused,
                node.n_foreign) == (2, 0, 0, 0, 0)
        node._on_hip(_cdr(hip_torque_msg(0, 2.5, None, *ids)))    # not a repeat: late
        assert (node.n_received, node.n_hip_late) == (3, 1)
        node._on_hip(_cdr(hip_torque_msg(1, 0.0, None, *ids)))
        assert node.plant.k == 2
    finally:
        node.destroy_node()


class _FakePlant:
    """A plant's side of tick 0 in this process (a state and a status writer, readers on the
    command topics created when the test says, an executor spun only while waiting), and a
    real controller process of its run started when the test says."""

    def __init__(self, tmp_path, name: str, **controller):
        from tslip_vp.config import load_scenario
        from tslip_vp.ros import topics as T
        from tslip_vp.ros.launch import params_file_for
        from tslip_vp_msgs.msg import EpisodeStatus, State
        path = scenario(tmp_path, name, n_steps=3, terrain=LEVEL)
        self.sc = load_scenario(path)
        self.ns, self.run_id = unique_ns(name), T.new_id()
        self.params = params_file_for(path, tmp_path, self.ns, controller=dict(
            {"transport.run_id": self.run_id}, **controller))
        self.ctx = Context()
        rclpy.init(context=self.ctx, domain_id=DOMAIN_ID)
        self.node = rclpy.create_node("fake_plant", namespace=self.ns, context=self.ctx)
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.state = self.node.create_publisher(State, T.STATE, T.STREAM_QOS)
        self.status = self.node.create_publisher(EpisodeStatus, T.EPISODE_STATUS, T.STATUS_QOS)
        self.readers = []
        self.ctrl = None
        self._log = tmp_path / "controller.err"

    def start_controller(self):
        from tslip_vp.ros.launch import executable, ros_args
        with open(self._log, "w") as err:
            self.ctrl = subprocess.Popen(executable("controller")
                                         + ros_args(self.params, self.ns, clock_remap=True),
                                         env=env(), stdout=subprocess.DEVNULL, stderr=err)

    def log(self) -> str:
        return self._log.read_text()

    def publish_status(self, code: int, reason: str = "", final: bool = False):
        from tslip_vp.ros import topics as T
        from tslip_vp_msgs.msg import EpisodeStatus
        self.status.publish(EpisodeStatus(run_id=self.run_id, code=code, reason=reason,
                                          status=T.STATUS_NAMES[code], final=final))

    def readers_on_commands(self):
        """A reader on hip_torque and one on touchdown; what they receive, as bytes."""
        from tslip_vp.ros import topics as T
        from tslip_vp_msgs.msg import HipTorqueCommand, TouchdownCommand
        got = {"hip": [], "td": []}
        for key, typ, topic in (("hip", HipTorqueCommand, T.HIP_TORQUE),
                                ("td", TouchdownCommand, T.TOUCHDOWN)):
            self.readers.append(self.node.create_subscription(
                typ, topic, got[key].append, T.COMMAND_QOS, raw=True))
        return got

    def wait(self, pred, timeout: float) -> bool:
        end = time.monotonic() + timeout
        while not pred():
            if time.monotonic() > end:
                return False
            self.ex.spin_once(timeout_sec=0.02)
        return True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.ctrl is not None and self.ctrl.poll() is None:
            self.ctrl.kill()
            self.ctrl.wait()
        self.ex.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)


def test_the_answers_to_state_0_reach_a_plant_reader_that_matched_after_they_went_out(tmp_path):
    """The order of events forced: the controller's writers first match readers that are not
    the plant's (they count as matched), it answers State 0, and only then do the plant's
    own readers appear. Without the handshake they never get the answers (volatile topics,
    sent once); with it the controller sends them again, byte for byte (and when the plant
    says it still waits at tick 0), and stops once a State of a later tick shows that the
    plant has them."""
    from tslip_vp.core.engine import Plant
    from tslip_vp.ros.wire import HipWire, StateWire
    from tslip_vp_msgs.msg import EpisodeStatus as S
    with _FakePlant(tmp_path, "late_reader", **{"transport.discovery_timeout": 300.0}) as fake:
        decoy = fake.readers_on_commands()        # not the plant's, matched first
        fake.start_controller()
        assert fake.wait(lambda: fake.state.get_subscription_count() >= 1
                         and all(r.get_publisher_count() >= 1 for r in fake.readers), 300), \
            fake.log()
        wire = StateWire(fake.run_id, fake.sc.sim.control_rate)
        obs = Plant.from_scenario(fake.sc).observation()
        fake.state.publish(wire.encode(obs, 0))
        assert fake.wait(lambda: decoy["td"] and decoy["hip"], 60), fake.log()
        own = fake.readers_on_commands()          # the plant's readers, matched after
        assert fake.wait(lambda: own["td"] and own["hip"], 30), \
            "the plant's readers never got the answers to State 0\n" + fake.log()
        assert own["td"][0] == decoy["td"][0] and own["hip"][0] == decoy["hip"][0]
        hip = HipWire()
        assert [hip.decode(m).tick for m in own["hip"]] == [0] * len(own["hip"])
        # lost on the way however: the plant's status says it waits at tick 0
        n = len(own["td"])
        fake.publish_status(S.WAITING, "for tick 0")
        assert fake.wait(lambda: len(own["td"]) > n, 30), fake.log()
        assert own["td"][n] == own["td"][0]
        assert "sent again: the plant waits: for tick 0" in fake.log()
        fake.state.publish(wire.encode(obs, 1))   # the plant has them: tick 1
        assert fake.wait(lambda: any(hip.decode(m).tick == 1 for m in own["hip"]), 30), \
            fake.log()
        fake.publish_status(S.COMPLETED, final=True)
        assert fake.ctrl.wait(30) == 0, fake.log()


def test_a_controller_waits_for_its_plant_while_the_plant_warms_up(tmp_path):
    """A plant announces itself before its warm-up (loading or compiling the kernel: minutes
    with a cold numba cache); its controller does not count that against
    transport.discovery_timeout while the plant is in the graph, and counts again from the
    plant's next status."""
    from tslip_vp.ros.topics import WARMING_UP
    from tslip_vp_msgs.msg import EpisodeStatus as S
    # longer than discovery itself, which the timeout counts (from the controller's start): with
    # Fast DDS's defaults this process's participant announced itself every 3 s, and the
    # controller saw the fake's status writer only 1.9 s after its start (0.001-2.9 s in 9
    # runs): at 1 s, 4 of 5 runs failed (load 5.5). It now has the suite's profile, as a real
    # plant (conftest.py: announced every 0.5 s); 5 s leaves room for a loaded machine
    timeout = 5.0
    with _FakePlant(tmp_path, "warming", **{"transport.discovery_timeout": timeout}) as fake:
        fake.publish_status(S.STARTING, WARMING_UP)
        fake.start_controller()
        assert fake.wait(lambda: fake.state.get_subscription_count() >= 1
                         or fake.ctrl.poll() is not None, 300), fake.log()
        # three discovery timeouts of warm-up: the controller waits
        assert not fake.wait(lambda: fake.ctrl.poll() is not None, 3 * timeout), fake.log()
        t0 = time.monotonic()
        fake.publish_status(S.STARTING, "waiting for the controller")
        assert fake.wait(lambda: fake.ctrl.poll() is not None, 60), fake.log()
        assert fake.ctrl.returncode == 2 and "no plant" in fake.log(), fake.log()
        assert time.monotonic() - t0 >= timeout      # counted from that status
