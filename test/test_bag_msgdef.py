"""schema_text / type_hash: rosbag2's ros2msg text, checked against the installed
files and two independent parsers (rosbags, mcap_ros2)."""

import math
import os
import sys
from pathlib import Path

import pytest

os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)

from ament_index_python.packages import get_package_share_directory  # noqa: E402
from builtin_interfaces.msg import Time  # noqa: E402
from geometry_msgs.msg import Point, PoseStamped  # noqa: E402
from mcap_ros2._dynamic import generate_dynamic  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402
from rosbags.typesys import Stores, get_types_from_msg, get_typestore  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from std_msgs.msg import ColorRGBA, Header  # noqa: E402
from visualization_msgs.msg import Marker, MarkerArray, UVCoordinate  # noqa: E402

from tslip_vp.bag import BagError, schema_text, type_hash  # noqa: E402
from tslip_vp.bag.msgdef import field_type_names  # noqa: E402

SEP = "\n" + "=" * 80 + "\n"
REPO = Path(__file__).resolve().parents[1]


def installed(name):
    """The installed .msg text of 'pkg/Type' or 'pkg/msg/Type'."""
    pkg, *_, typ = name.split("/")
    return (Path(get_package_share_directory(pkg)) / "msg" / f"{typ}.msg").read_text()


def sections(text):
    """[(name or None for the root, text)] of a ros2msg schema."""
    root, *deps = text.split(SEP)
    out = [(None, root)]
    for d in deps:
        head, body = d.split("\n", 1)
        assert head.startswith("MSG: ")
        out.append((head[5:], body))
    return out


def test_header_is_its_file_then_time():
    text = schema_text("std_msgs/msg/Header")
    assert text == (installed("std_msgs/Header") + SEP + "MSG: builtin_interfaces/Time\n"
                    + installed("builtin_interfaces/Time"))


def test_pose_stamped_is_depth_first_alphabetical_named_as_fields_spell_them():
    names = [n for n, _ in sections(schema_text("geometry_msgs/msg/PoseStamped"))]
    assert names == [None, "geometry_msgs/Pose", "geometry_msgs/Point", "geometry_msgs/Quaternion",
                     "std_msgs/Header", "builtin_interfaces/Time"]


def test_marker_array_has_every_nested_type_once_with_its_installed_text():
    secs = sections(schema_text("visualization_msgs/msg/MarkerArray"))
    names = [n for n, _ in secs[1:]]
    assert names[0] == "visualization_msgs/Marker"
    assert len(names) == len(set(names))
    # Marker spells UVCoordinate and MeshFile without a package: rosbag2 adds its own.
    assert {"visualization_msgs/UVCoordinate", "visualization_msgs/MeshFile",
            "sensor_msgs/CompressedImage", "std_msgs/Header", "builtin_interfaces/Time",
            "builtin_interfaces/Duration", "geometry_msgs/Point", "std_msgs/ColorRGBA"} <= set(names)
    assert secs[0][1] == installed("visualization_msgs/MarkerArray")
    for name, body in secs[1:]:
        assert body == installed(name)
    # Marker's own dependencies come right after it, in alphabetical order.
    marker_deps = sorted(field_type_names(installed("visualization_msgs/Marker"), "visualization_msgs"))
    assert [n for n in names[1:] if n in marker_deps][:3] == marker_deps[:3]


def test_clock():
    names = [n for n, _ in sections(schema_text("rosgraph_msgs/msg/Clock"))]
    assert names == [None, "builtin_interfaces/Time"]
    assert schema_text("rosgraph_msgs/Clock") == schema_text("rosgraph_msgs/msg/Clock")


def sample_messages():
    h = Header(frame_id="world", stamp=Time(sec=12, nanosec=345))
    p = PoseStamped(header=h)
    p.pose.position.x, p.pose.orientation.w = 1.5, math.sqrt(0.5)
    m = Marker(header=h, ns="leg", id=3, type=Marker.LINE_STRIP, text="hello")
    m.points = [Point(x=1.0, y=2.0, z=3.0), Point(x=-1.0)]
    m.colors = [ColorRGBA(r=0.25, a=1.0)] * 2
    m.uv_coordinates = [UVCoordinate(u=0.5, v=0.75)]
    m.texture.format = "png"
    m.texture.data = bytes(range(10))
    m.mesh_file.filename = "leg.stl"
    return {
        "std_msgs/msg/Header": h,
        "geometry_msgs/msg/PoseStamped": p,
        "visualization_msgs/msg/MarkerArray": MarkerArray(markers=[m, Marker(id=4)]),
        "rosgraph_msgs/msg/Clock": Clock(clock=Time(sec=7, nanosec=8)),
    }


def same(decoded, original):
    """Field-by-field comparison of a decoded message with the rclpy original."""
    for field in original.get_fields_and_field_types():
        a, b = getattr(decoded, field), getattr(original, field)
        if hasattr(b, "get_fields_and_field_types"):
            same(a, b)
        elif isinstance(b, (list, tuple)) and b and hasattr(b[0], "get_fields_and_field_types"):
            assert len(a) == len(b)
            for x, y in zip(a, b):
                same(x, y)
        elif isinstance(b, (bytes, list, tuple)) or hasattr(b, "tolist"):
            assert list(a) == list(b), field
        else:
            assert a == pytest.approx(b) if isinstance(b, float) else a == b, field


@pytest.mark.parametrize("type_name", list(sample_messages()))
def test_rosbags_parses_the_text_hashes_it_as_installed_and_decodes(type_name):
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(schema_text(type_name), type_name))
    h = type_hash(type_name)
    assert h.startswith("RIHS01_") and store.hash_rihs01(type_name) == h
    msg = sample_messages()[type_name]
    same(store.deserialize_cdr(serialize_message(msg), type_name), msg)


@pytest.mark.parametrize("type_name", list(sample_messages()))
def test_mcap_ros2_decodes_with_the_text(type_name):
    decoder = generate_dynamic(type_name, schema_text(type_name))[type_name]
    msg = sample_messages()[type_name]
    same(decoder(serialize_message(msg)), msg)


DEMO = """\
# A comment naming geometry_msgs/Pose, which is not a field
int32 MODE_RUN=1          # a constant
string GREETING="hi # not a comment"
bool flag
byte b
char c
float32 f32
float64[] f64s
int8[3] fixed
uint8[<=4] bounded
string<=10 short_name
string<=5[<=2] short_names
wstring wide
uint64 count 7  # a default value

Part[] parts               # same package, relative name
Part single
geometry_msgs/Point[<=3] points
std_msgs/Header header
builtin_interfaces/Duration timeout
"""
PART = "float64 weight\nbuiltin_interfaces/Time stamp\n"


@pytest.fixture()
def demo_prefix(tmp_path, monkeypatch):
    """An ament prefix holding a package with builtins, arrays, bounds, constants, comments."""
    (tmp_path / "share/ament_index/resource_index/packages").mkdir(parents=True)
    (tmp_path / "share/ament_index/resource_index/packages/tslip_bagtest_msgs").write_text("")
    msg = tmp_path / "share/tslip_bagtest_msgs/msg"
    msg.mkdir(parents=True)
    (msg / "Demo.msg").write_text(DEMO)
    (msg / "Part.msg").write_text(PART)
    monkeypatch.setenv("AMENT_PREFIX_PATH", f"{tmp_path}{os.pathsep}{sys.prefix}")


def test_builtins_arrays_bounds_constants_comments(demo_prefix):
    assert field_type_names(DEMO, "tslip_bagtest_msgs") == {
        "tslip_bagtest_msgs/Part", "geometry_msgs/Point", "std_msgs/Header", "builtin_interfaces/Duration"}
    text = schema_text("tslip_bagtest_msgs/msg/Demo")
    assert [n for n, _ in sections(text)] == [
        None, "builtin_interfaces/Duration", "geometry_msgs/Point", "std_msgs/Header",
        "builtin_interfaces/Time", "tslip_bagtest_msgs/Part"]
    assert sections(text)[0][1] == DEMO and sections(text)[-1][1] == PART
    assert type_hash("tslip_bagtest_msgs/msg/Demo") == ""  # no .json installed: no hash
    types = get_types_from_msg(text, "tslip_bagtest_msgs/msg/Demo")
    assert {"tslip_bagtest_msgs/msg/Demo", "tslip_bagtest_msgs/msg/Part", "std_msgs/msg/Header"} <= set(types)
    assert "tslip_bagtest_msgs/msg/Demo" in generate_dynamic("tslip_bagtest_msgs/msg/Demo", text)


def test_unknown_types_give_a_clear_error():
    with pytest.raises(BagError, match="no_such_msgs"):
        schema_text("no_such_msgs/msg/Thing")
    with pytest.raises(BagError, match="std_msgs/msg/NoSuchType is not installed"):
        schema_text("std_msgs/msg/NoSuchType")
    with pytest.raises(BagError, match="not a ROS message type name"):
        schema_text("Header")


CONTRACT = sorted(p.stem for p in (REPO / "msg_defs/tslip_vp_msgs/msg").glob("*.msg"))


@pytest.mark.parametrize("name", CONTRACT)
def test_project_messages_are_installed_and_hash_as_rosbags_computes(name):
    # ./setup builds them: a missing package is a broken setup, a failure (not a skip)
    get_package_share_directory("tslip_vp_msgs")
    type_name = f"tslip_vp_msgs/msg/{name}"
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(schema_text(type_name), type_name))
    assert store.hash_rihs01(type_name) == type_hash(type_name)
