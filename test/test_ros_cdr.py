"""tslip_vp.ros.cdr: the generated codec against rclpy's own serialization (no DDS)."""
import math
import random
import struct

import pytest
from rclpy.serialization import deserialize_message, serialize_message

from tslip_vp.ros import cdr

HOT = ["tslip_vp_msgs/msg/State", "tslip_vp_msgs/msg/HipTorqueCommand",
       "tslip_vp_msgs/msg/TouchdownCommand", "tslip_vp_msgs/msg/ContactEvent",
       "rosgraph_msgs/msg/Clock"]
OTHERS = ["tslip_vp_msgs/msg/StepSummary", "tslip_vp_msgs/msg/EpisodeStatus",
          "tslip_vp_msgs/msg/CommandRefusal", "tslip_vp_msgs/msg/RecorderProgress"]
# beyond the project's types: fixed arrays, sequences, byte/char/bool/float32, a fixed-size type
GENERAL = ["sensor_msgs/msg/Imu", "sensor_msgs/msg/LaserScan", "sensor_msgs/msg/CompressedImage",
           "std_msgs/msg/Byte", "std_msgs/msg/Char", "std_msgs/msg/Bool", "std_msgs/msg/UInt8",
           "std_msgs/msg/Int16", "geometry_msgs/msg/PoseWithCovarianceStamped"]

INT_RANGES = {"b": (-2**7, 2**7 - 1), "B": (0, 2**8 - 1), "h": (-2**15, 2**15 - 1),
              "H": (0, 2**16 - 1), "i": (-2**31, 2**31 - 1), "I": (0, 2**32 - 1),
              "q": (-2**63, 2**63 - 1), "Q": (0, 2**64 - 1)}


def _float(rng, code):
    kind = rng.randrange(8)
    if code == "f":          # float32 fields hold what a float32 can
        pick = [0.0, -0.0, math.inf, -math.inf, 3.4028234663852886e38, 1.401298464324817e-45]
        return pick[kind] if kind < len(pick) else struct.unpack("<f", struct.pack("<f", rng.uniform(-1e6, 1e6)))[0]
    if kind == 0:            # NaN with a random payload and sign
        bits = (rng.getrandbits(1) << 63) | (0x7FF << 52) | (rng.getrandbits(51) | 1)
        return struct.unpack("<d", struct.pack("<Q", bits))[0]
    return [None, math.inf, -math.inf, -0.0, 5e-324, 1.7976931348623157e308,
            2.2250738585072014e-308][kind] if kind < 7 else rng.uniform(-1e9, 1e9)


def _value(rng, leaf):
    def one(code):
        if code in INT_RANGES:
            lo, hi = INT_RANGES[code]
            return rng.choice([lo, hi, 0, rng.randint(lo, hi)])
        if code in "fd":
            return _float(rng, code)
        if code == "?":
            return rng.random() < 0.5
        if code == "c":
            return bytes([rng.randrange(256)])
        raise AssertionError(code)
    if leaf.kind == "string":
        alphabet = "world abcXYZ_0189/\u00e9\u6f22\U0001f600"
        return "".join(rng.choice(alphabet) for _ in range(rng.choice([0, 1, 3, 7, 8, 33])))
    if leaf.kind == "array":
        return tuple(one(leaf.code) for _ in range(leaf.n))
    if leaf.kind == "sequence":
        return tuple(one(leaf.code) for _ in range(rng.choice([0, 1, 2, 5, 17])))
    return one(leaf.code)


def _bits(values):
    """Comparable form: floats as bit patterns (NaN payloads, -0.0), arrays flattened."""
    out = []
    for v in values:
        if isinstance(v, (tuple, list)) or type(v).__name__ in ("array", "ndarray"):
            out.append(_bits(list(v)))
        elif isinstance(v, float):
            out.append(("f", struct.pack("<d", v)))
        else:
            out.append(v)
    return tuple(out)


def _check_one(c, values):
    msg = c.to_msg(values)
    ours = c.pack(values)
    theirs = bytes(serialize_message(msg))
    assert len(ours) == len(theirs), (c.type_name, len(ours), len(theirs))
    # every byte equal but padding, which Fast CDR does not initialise: a byte where the
    # two differ must be one rclpy's own deserializer ignores
    for i in (i for i in range(len(ours)) if ours[i] != theirs[i]):
        assert ours[i] == 0, (c.type_name, i)
        flipped = bytearray(theirs)
        flipped[i] ^= 0xFF
        again = deserialize_message(bytes(flipped), c.msg_class)
        assert _bits(c.from_msg(again)) == _bits(c.from_msg(msg)), \
            f"{c.type_name}: byte {i} differs from rclpy's and is not padding"
    assert _bits(c.unpack(theirs)) == _bits(c.from_msg(msg))
    assert _bits(c.from_msg(deserialize_message(ours, c.msg_class))) == _bits(c.from_msg(msg))
    return ours


@pytest.mark.parametrize("type_name", HOT + OTHERS + GENERAL)
def test_codec_equals_rclpy_serialization_on_random_messages(type_name):
    c = cdr.codec(type_name)
    rng = random.Random(type_name)
    for _ in range(60):
        _check_one(c, tuple(_value(rng, leaf) for leaf in c.leaves))


FIXED = HOT + OTHERS + ["sensor_msgs/msg/Imu", "geometry_msgs/msg/PoseWithCovarianceStamped",
                         "std_msgs/msg/Byte", "std_msgs/msg/Char", "std_msgs/msg/Bool",
                         "std_msgs/msg/Int16"]


def _fixed_values(fx, t):
    """The leaf values of a Fixed layout's struct tuple."""
    out = []
    for leaf, p in zip(fx.codec.leaves, fx.pos):
        out.append(t[p:p + leaf.n] if leaf.kind == "array" else
                   t[p][:-1].decode() if leaf.kind == "string" else t[p])
    return tuple(out)


@pytest.mark.parametrize("type_name", FIXED)
def test_fixed_layout_equals_the_codec_on_random_messages(type_name):
    """cdr.Fixed (the per-tick path: one struct for the messages with given strings) packs
    and unpacks every message of its layout as the general codec does, and refuses (None)
    every other layout, so the caller falls back to the general unpack."""
    c = cdr.codec(type_name)
    rng = random.Random("fixed " + type_name)
    strings = [i for i, leaf in enumerate(c.leaves) if leaf.kind == "string"]
    for _ in range(20):
        v = tuple(_value(rng, leaf) for leaf in c.leaves)
        fx = c.fixed(v)
        for _ in range(5):          # other values, the same strings
            w = list(_value(rng, leaf) for leaf in c.leaves)
            for i in strings:
                w[i] = v[i]
            data = c.pack(w)
            assert fx.struct.pack(*fx.args(w)) == data
            assert _bits(_fixed_values(fx, fx.unpack(data))) == _bits(c.unpack(data))
        data = c.pack(v)
        assert fx.unpack(data[:-1]) is None and fx.unpack(data + b"\x00") is None
        assert fx.unpack(b"\x00\x00" + data[2:]) is None        # not little-endian CDR
        for i in strings:           # a string of the same length, another one: not this layout
            other = list(v)
            n = len(v[i].encode())
            other[i] = "a" * n if v[i] != "a" * n else "b" * n
            if n:
                assert fx.unpack(c.pack(other)) is None
                with pytest.raises(cdr.CodecError, match="strings differ"):
                    fx.args(other)
    if any(leaf.kind == "sequence" for leaf in c.leaves):
        raise AssertionError("a type with a sequence has no fixed layout")


def test_fixed_layout_refuses_sequences():
    c = cdr.codec("sensor_msgs/msg/LaserScan")
    with pytest.raises(cdr.CodecError, match="no fixed layout"):
        c.fixed(c.from_msg(c.msg_class()))


def test_hot_messages_default_and_nan_payloads_survive_both_ways():
    c = cdr.codec("tslip_vp_msgs/msg/State")
    nan = struct.unpack("<d", struct.pack("<Q", 0xFFF0_0000_DEAD_BEEF))[0]
    v = list(c.from_msg(c.msg_class()))
    v[c.index("x")] = nan
    v[c.index("header.frame_id")] = "world"
    data = c.pack(v)
    assert struct.pack("<d", c.unpack(data)[c.index("x")]) == struct.pack("<d", nan)
    back = deserialize_message(data, c.msg_class)
    assert struct.pack("<d", back.x) == struct.pack("<d", nan)


def test_layout_follows_the_definition_and_a_wrong_one_is_refused(monkeypatch):
    """A codec is generated from what it reads; if that is not the installed type (its
    RIHS01 hash differs), codec() refuses instead of encoding a different layout."""
    real = cdr.definition("tslip_vp_msgs/msg/HipTorqueCommand")
    assert [f.name for f in real] == ["header", "run_id", "controller_id", "tick", "torque"]
    cdr.codec.cache_clear()
    text = ("std_msgs/Header header\nuint64 run_id\nuint64 controller_id\nuint32 tick\n"
            "float64 torque\n")
    monkeypatch.setattr(cdr, "definition", _patched(cdr.definition, "tslip_vp_msgs/msg/HipTorqueCommand",
                                                   cdr.parse_fields(text, "tslip_vp_msgs")))
    with pytest.raises(cdr.CodecError, match="hashes to"):
        cdr.codec("tslip_vp_msgs/msg/HipTorqueCommand")
    cdr.codec.cache_clear()


def _patched(orig, name, fields):
    def definition(t):
        return tuple(fields) if t == name else orig(t)
    return definition


def test_type_hashes_equal_every_installed_one():
    from tslip_vp.bag.msgdef import type_hash
    for t in HOT + OTHERS + GENERAL + ["std_msgs/msg/Header", "builtin_interfaces/msg/Time"]:
        assert cdr.type_hash(t) == type_hash(t), t


def test_unsupported_and_malformed_input_is_a_codec_error():
    with pytest.raises(cdr.CodecError, match="arrays of"):
        cdr.Codec("sensor_msgs/msg/JointState")       # string[]
    c = cdr.codec("tslip_vp_msgs/msg/HipTorqueCommand")
    good = c.pack(c.from_msg(c.msg_class()))
    with pytest.raises(cdr.CodecError, match="malformed"):
        c.unpack(good[:20])
    with pytest.raises(cdr.CodecError, match="little-endian"):
        c.unpack(b"\x00\x00" + good[2:])


def test_parser_reads_constants_defaults_bounds_and_arrays():
    fields = cdr.parse_fields(
        "# comment\nuint8 A=1\nuint8 B = 2  # spaced\nstring<=5 s \"x#y\"\nint32[3] a\n"
        "float64[] q\nuint16[<=4] r\nHeader h\ngeometry_msgs/Point p\n", "std_msgs")
    got = [(f.name, f.base, f.string_bound, f.array, f.n) for f in fields]
    assert got == [("s", "string", 5, None, 0), ("a", "int32", 0, "fixed", 3),
                   ("q", "float64", 0, "sequence", 0), ("r", "uint16", 0, "bounded", 4),
                   ("h", "std_msgs/msg/Header", 0, None, 0),
                   ("p", "geometry_msgs/msg/Point", 0, None, 0)]
