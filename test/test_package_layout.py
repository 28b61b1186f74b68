"""The workspace that ./setup builds, as ROS tools see it.

Run with ``./tslip-vp test`` (that sets AMENT_PREFIX_PATH, PYTHONPATH and
LD_LIBRARY_PATH from .venv and install/). These check what ``ros2 run`` and a
bag writer rely on: the ament index knows tslip_vp and its executables, and
tslip_vp_msgs is built, current and serializable.
"""

import math
import os
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
MSG_SRC = REPO / 'msg_defs' / 'tslip_vp_msgs' / 'msg'
MSG_NAMES = ['State', 'ContactEvent', 'HipTorqueCommand', 'TouchdownCommand', 'StepSummary']


def test_ament_index_finds_tslip_vp():
    from ament_index_python.packages import get_package_prefix, get_package_share_directory

    prefix = Path(get_package_prefix('tslip_vp'))
    assert (prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'tslip_vp').is_file()
    assert (Path(get_package_share_directory('tslip_vp')) / 'package.xml').is_file()


@pytest.mark.parametrize('exe', ['plant', 'controller', 'recorder', 'player', 'bringup'])
def test_ros2_run_finds_executables(exe):
    # `ros2 run tslip_vp EXE` looks for <prefix>/lib/tslip_vp/EXE.
    from ament_index_python.packages import get_package_prefix

    path = Path(get_package_prefix('tslip_vp')) / 'lib' / 'tslip_vp' / exe
    assert path.is_file(), f'{path} missing: run ./setup'
    assert os.access(path, os.X_OK), f'{path} is not executable'


def test_ament_index_finds_wheel_packages():
    # The wheels' own packages (std_msgs for Header, ...) are found too: a bag
    # writer reads their .msg files for the schema.
    from ament_index_python.packages import get_package_share_directory

    assert (Path(get_package_share_directory('std_msgs')) / 'msg' / 'Header.msg').is_file()


def _source_field_names(msg_file):
    names = []
    for line in msg_file.read_text().splitlines():
        line = line.split('#', 1)[0].strip()
        if not line or '=' in line:  # blank, comment or constant
            continue
        names.append(line.split()[1])
    return names


@pytest.mark.parametrize('name', MSG_NAMES)
def test_generated_messages_match_sources(name):
    import tslip_vp_msgs.msg as msgs

    cls = getattr(msgs, name)
    built = list(cls.get_fields_and_field_types().keys())
    src = _source_field_names(MSG_SRC / f'{name}.msg')
    assert built == src, f'{name}: the built message is stale or differs from {name}.msg: run ./setup'


def _state():
    from tslip_vp_msgs.msg import State

    s = State()
    s.header.stamp.sec = 3
    s.header.stamp.nanosec = 250_000_000
    s.header.frame_id = 'world'
    s.tick = 3250
    s.step = 7
    s.phase = State.PHASE_STANCE
    s.x, s.y, s.x_dot, s.y_dot = 4.25, 1.03, 5.5, -0.75
    s.theta, s.theta_dot = math.pi / 2 + 0.01, -0.3
    s.foot_x, s.foot_y = 4.4, 0.05
    s.leg_length, s.leg_length_dot, s.leg_angle = 0.93, -0.8, 1.4
    s.leg_force, s.grf_x, s.grf_y = 1800.5, -120.25, 1790.0
    s.hip_torque = -12.5
    s.ground_height = 0.05
    return s


def _assert_same(a, b):
    for field in a.get_fields_and_field_types():
        va, vb = getattr(a, field), getattr(b, field)
        if hasattr(va, 'get_fields_and_field_types'):
            _assert_same(va, vb)
        else:
            assert va == vb, field


def test_state_round_trips_through_cdr():
    from rclpy.serialization import deserialize_message, serialize_message
    from tslip_vp_msgs.msg import State

    s = _state()
    data = serialize_message(s)
    assert isinstance(data, bytes) and len(data) > 100
    back = deserialize_message(data, State)
    _assert_same(s, back)
    assert back.x == 4.25 and back.tick == 3250 and back.header.frame_id == 'world'
    assert back == s


def test_nested_state_round_trips_in_contact_event():
    from rclpy.serialization import deserialize_message, serialize_message
    from tslip_vp_msgs.msg import ContactEvent

    e = ContactEvent()
    e.type = ContactEvent.TAKEOFF
    e.reason = ContactEvent.REASON_GRF_ZERO
    e.step, e.tick, e.time = 7, 3250, 3.2487
    e.state = _state()
    e.theta_dot_takeoff = -0.3
    back = deserialize_message(serialize_message(e), ContactEvent)
    _assert_same(e, back)
    assert back.state.grf_y == 1790.0


@pytest.mark.parametrize('name', MSG_NAMES)
def test_type_description_installed(name):
    # rosidl's type description (with the RIHS01 type hash) sits beside the
    # .msg in share/: what a bag writer or a real ROS graph uses.
    from ament_index_python.packages import get_package_share_directory

    share = Path(get_package_share_directory('tslip_vp_msgs')) / 'msg'
    assert (share / f'{name}.msg').is_file()
    text = (share / f'{name}.json').read_text()
    assert re.search(r'"RIHS01_[0-9a-f]{64}"', text), f'no RIHS01 hash in {name}.json'


def test_the_wrapper_exports_what_colcons_setup_does():
    # ./tslip-vp sources ./setup's record of install/setup.bash's exports (no Python start
    # per call); the environment a command gets must be the one setup.bash gives it
    import subprocess
    assert (REPO / 'install' / 'tslip_vp_env.bash').is_file(), 'run ./setup'
    caller = {k: v for k, v in os.environ.items() if k != 'LD_LIBRARY_PATH'}   # a shell's

    def env_of(cache):
        out = subprocess.run([str(REPO / 'tslip-vp'), 'exec', 'env', '-0'], check=True,
                             env=dict(caller, TSLIP_VP_ENV_CACHE=cache), capture_output=True)
        return dict(kv.split('=', 1) for kv in out.stdout.decode().split('\0')[:-1]
                    if not kv.startswith(('TSLIP_VP_ENV_CACHE=', '_=')))
    cached, sourced = env_of('1'), env_of('0')
    assert cached == sourced
    assert str(REPO / 'install') in cached['AMENT_PREFIX_PATH'].split(':')
