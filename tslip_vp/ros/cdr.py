"""A CDR codec for the node pair's hot messages, generated from the installed .msg files.

rclpy turns a message object into CDR (and back) through C conversions that cost
tens of microseconds per State; a struct.pack of the same values costs about one.
This module reads a type's installed definition (share/<pkg>/msg/<Type>.msg, the
file rosidl generated the type support from, and those of its nested types),
writes a pack/unpack function pair for its CDR layout (XCDR1 little endian, what
Fast DDS puts on the wire and rosbag2 stores) and compiles it. Nodes publish the
bytes (`Publisher.publish(bytes)`) and take raw subscriptions; every other
reader sees ordinary messages of the same type.

The layout follows the definition, so a field change needs no code change here.
So that a misread definition cannot go unnoticed, each codec computes the type's
RIHS01 hash (REP 2011) from what it parsed and refuses to exist unless that equals
the hash rosidl installed (share/<pkg>/msg/<Type>.json); `check_endpoints` also
compares it with the hash the loaded type support announces on the graph.

Values are flat tuples of leaves in definition order, nested messages expanded
depth first: State is (header.stamp.sec, header.stamp.nanosec, header.frame_id,
run_id, tick, ...); `Codec.index(name)` gives a leaf's position. Fixed arrays and
sequences of primitives are one leaf each (a tuple). Padding is written as zeros
(Fast CDR leaves it uninitialised: the only bytes where rclpy's output differs).
"""
from __future__ import annotations

import hashlib
import importlib
import json
import re
import struct
from functools import lru_cache
from typing import Dict, List, Optional, Sequence, Tuple

ENCAPSULATION = b"\x00\x01\x00\x00"      # CDR, little endian, no options

# .msg primitive -> (struct code, size, RIHS01 field type id)
PRIMITIVES = {
    "bool": ("?", 1, 15), "byte": ("c", 1, 16), "char": ("B", 1, 3),
    "int8": ("b", 1, 2), "uint8": ("B", 1, 3), "int16": ("h", 2, 4), "uint16": ("H", 2, 5),
    "int32": ("i", 4, 6), "uint32": ("I", 4, 7), "int64": ("q", 8, 8), "uint64": ("Q", 8, 9),
    "float32": ("f", 4, 10), "float64": ("d", 8, 11),
}
STRING_ID, WSTRING_ID, BOUNDED_STRING_ID, BOUNDED_WSTRING_ID, NESTED_ID = 17, 18, 21, 22, 1
ARRAY_OFFSET, BOUNDED_SEQ_OFFSET, SEQ_OFFSET = 48, 96, 144

_FIELD = re.compile(r"^\s*(?P<type>[^\s#]+)\s+(?P<name>[A-Za-z][A-Za-z0-9_]*)\s*(?P<const>=)?")
_TYPE = re.compile(r"^(?P<base>[A-Za-z][A-Za-z0-9_]*(?:/[A-Za-z][A-Za-z0-9_]*){0,2})"
                   r"(?:<=(?P<sbound>\d+))?(?:\[(?P<arr><=)?(?P<n>\d*)\])?$")


class CodecError(RuntimeError):
    """A definition this codec cannot encode, or one that does not match the installed type."""


class Field:
    __slots__ = ("name", "base", "string_bound", "array", "n")

    def __init__(self, name, base, string_bound, array, n):
        self.name, self.base, self.string_bound = name, base, string_bound
        self.array = array      # None | 'fixed' | 'bounded' | 'sequence'
        self.n = n              # fixed size or bound (0: none)

    @property
    def nested(self) -> bool:
        return self.base not in PRIMITIVES and self.base not in ("string", "wstring")


def _full_name(base: str, package: str) -> str:
    parts = base.split("/")
    if len(parts) == 1:
        return f"{package}/msg/{parts[0]}"
    if len(parts) == 2:
        return f"{parts[0]}/msg/{parts[1]}"
    return base


def parse_fields(text: str, package: str) -> List[Field]:
    """The fields of a .msg text (constants and comments skipped), types fully named."""
    out = []
    for line in text.splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        m = _FIELD.match(line)
        if not m:
            raise CodecError(f"cannot read the .msg line {line!r}")
        if m.group("const"):
            continue
        t = _TYPE.match(m.group("type"))
        if not t:
            raise CodecError(f"cannot read the field type {m.group('type')!r} in {line!r}")
        base = t.group("base")
        if base == "time" or base == "duration":        # ROS 1 names, still accepted by rosidl
            base = f"builtin_interfaces/{base.capitalize()}"
        if base not in PRIMITIVES and base not in ("string", "wstring"):
            base = _full_name(base, package)
        array, n = None, 0
        if t.group(0).endswith("]"):
            if t.group("arr"):
                array, n = "bounded", int(t.group("n"))
            elif t.group("n"):
                array, n = "fixed", int(t.group("n"))
            else:
                array = "sequence"
        sb = int(t.group("sbound")) if t.group("sbound") else 0
        out.append(Field(m.group("name"), base, sb, array, n))
    return out


@lru_cache(maxsize=None)
def definition(type_name: str) -> Tuple[Field, ...]:
    """The parsed installed definition of 'pkg/msg/Type'."""
    from ..bag.msgdef import _interface_file, split_type
    from ..bag.errors import BagError
    try:
        text = _interface_file(type_name, ".msg")
    except BagError as e:
        raise CodecError(str(e)) from None
    return tuple(parse_fields(text, split_type(type_name)[0]))


# -- RIHS01 (REP 2011) ------------------------------------------------------------------
def _field_type(f: Field) -> dict:
    if f.base in PRIMITIVES:
        tid = PRIMITIVES[f.base][2]
    elif f.base == "string":
        tid = BOUNDED_STRING_ID if f.string_bound else STRING_ID
    elif f.base == "wstring":
        tid = BOUNDED_WSTRING_ID if f.string_bound else WSTRING_ID
    else:
        tid = NESTED_ID
    tid += {None: 0, "fixed": ARRAY_OFFSET, "bounded": BOUNDED_SEQ_OFFSET,
            "sequence": SEQ_OFFSET}[f.array]
    return {"type_id": tid, "capacity": f.n if f.array in ("fixed", "bounded") else 0,
            "string_capacity": f.string_bound,
            "nested_type_name": f.base if f.nested else ""}


def _description(type_name: str) -> dict:
    return {"type_name": type_name,
            "fields": [{"name": f.name, "type": _field_type(f)} for f in definition(type_name)]}


def type_hash(type_name: str) -> str:
    """RIHS01 hash of the type as parsed here: sha256 of its description and every type
    it references (sorted by name) in REP 2011's JSON form, default values excluded."""
    refs, queue = set(), [f.base for f in definition(type_name) if f.nested]
    while queue:
        t = queue.pop()
        if t not in refs:
            refs.add(t)
            queue.extend(f.base for f in definition(t) if f.nested)
    doc = {"type_description": _description(type_name),
           "referenced_type_descriptions": [_description(t) for t in sorted(refs)]}
    text = json.dumps(doc, ensure_ascii=True, allow_nan=False, separators=(", ", ": "))
    return "RIHS01_" + hashlib.sha256(text.encode("utf-8")).hexdigest()


# -- layout -------------------------------------------------------------------------------
class _Leaf:
    __slots__ = ("path", "kind", "code", "size", "n")

    def __init__(self, path, kind, code="", size=0, n=0):
        self.path, self.kind, self.code, self.size, self.n = path, kind, code, size, n


def _leaves(type_name: str, prefix: str = "") -> List[_Leaf]:
    out = []
    for f in definition(type_name):
        path = prefix + f.name
        if f.nested:
            if f.array:
                raise CodecError(f"{type_name}.{f.name}: arrays of messages are not supported "
                                 "by tslip_vp.ros.cdr")
            out.extend(_leaves(f.base, path + "."))
        elif f.base == "wstring":
            raise CodecError(f"{type_name}.{f.name}: wstring is not supported by tslip_vp.ros.cdr")
        elif f.base == "string":
            if f.array:
                raise CodecError(f"{type_name}.{f.name}: arrays of strings are not supported "
                                 "by tslip_vp.ros.cdr")
            out.append(_Leaf(path, "string"))
        else:
            code, size, _ = PRIMITIVES[f.base]
            if f.array == "fixed":
                out.append(_Leaf(path, "array", code, size, f.n))
            elif f.array:
                out.append(_Leaf(path, "sequence", code, size, f.n))
            else:
                out.append(_Leaf(path, "scalar", code, size))
    return out


class _Segment:
    """A run of fixed-size items between variable-length parts."""

    def __init__(self):
        self.items = []     # (struct code, alignment, count, pack expression, leaf index | None)

    def formats(self, start: int) -> str:
        fmt, off = "<", start
        for code, align, count, _, _ in self.items:
            pad = -off % align
            fmt += "x" * pad + (f"{count}{code}" if count > 1 else code)
            off += pad + align * count
        return fmt


def _concat(ret, sizes) -> str:
    """The return expression: runs of scalar leaves of one segment as slices of its tuple."""
    pieces, run = [], None            # run: [segment, first, last]
    for r in ret + [None]:
        if isinstance(r, tuple) and run and r[0] == run[0] and r[1] == run[2] + 1:
            run[2] = r[1]
            continue
        if run:
            k, a, b = run
            pieces.append(f"t{k}" if (a, b + 1) == (0, sizes[k]) else f"t{k}[{a}:{b + 1}]")
            run = None
        if isinstance(r, tuple):
            run = [r[0], r[1], r[1]]
        elif r is not None:
            pieces.append(f"({r},)")
    return " + ".join(pieces) if pieces else "()"


class Codec:
    """pack(values) -> CDR bytes, unpack(bytes) -> values, for one message type."""

    def __init__(self, type_name: str):
        self.type_name = type_name
        self.type_hash = type_hash(type_name)
        self.leaves = _leaves(type_name)
        self.names = tuple(l.path for l in self.leaves)
        self._index = {n: i for i, n in enumerate(self.names)}
        self.plain = all(l.kind in ("scalar", "array") for l in self.leaves)
        self._compile()

    def index(self, name: str) -> int:
        """Position of the leaf 'a.b.c' in the value tuple."""
        try:
            return self._index[name]
        except KeyError:
            raise CodecError(f"{self.type_name} has no field {name!r}") from None

    @property
    def msg_class(self):
        pkg, ns, name = self.type_name.split("/")
        return getattr(importlib.import_module(f"{pkg}.{ns}"), name)

    # The generated code keeps a static offset while it can and a runtime one (o)
    # after the first variable-length part; a segment starting at a runtime offset
    # has one struct per residue of the offset modulo 8 (its padding differs).
    def _compile(self):
        env: Dict[str, object] = {"_ENC": ENCAPSULATION, "_pack": struct.pack,
                                  "_unpack_from": struct.unpack_from, "CodecError": CodecError,
                                  "_error": struct.error}
        pk = ["def pack(v):"]
        up = ["def unpack(b):", "    if b[:2] != b'\\x00\\x01':",
              f"        raise CodecError('{self.type_name}: not little-endian CDR')", "    try:"]
        parts, ret, sizes = ["_ENC"], [], {}
        state = {"static": 0, "seg": _Segment(), "nseg": 0}

        def flush():
            seg = state["seg"]
            if not seg.items:
                return
            k = state["nseg"]
            state["nseg"] += 1
            args = ", ".join(e for _, _, _, e, _ in seg.items)
            if state["static"] is not None:
                s = struct.Struct(seg.formats(state["static"]))
                env[f"_S{k}"] = s
                pk.append(f"    p{k} = _S{k}.pack({args})")
                up.append(f"        t{k} = _S{k}.unpack_from(b, {4 + state['static']})")
                state["static"] += s.size
            else:
                structs = tuple(struct.Struct(seg.formats(r)) for r in range(8))
                env[f"_S{k}"] = structs
                pk.append(f"    s = _S{k}[o & 7]; p{k} = s.pack({args}); o += s.size")
                up.append(f"        s = _S{k}[o & 7]; t{k} = s.unpack_from(b, 4 + o); o += s.size")
            parts.append(f"p{k}")
            j = 0
            for code, _, count, _, leaf in seg.items:
                if leaf == "scalar":
                    ret.append((k, j))
                elif leaf == "array":
                    ret.append(f"t{k}[{j}:{j + count}]")
                j += count
            sizes[k] = j
            state["seg"] = _Segment()

        def go_dynamic(expr_len: str):
            if state["static"] is not None:
                pk.append(f"    o = {state['static']} + {expr_len}")
                up.append(f"        o = {state['static']} + {expr_len}")
                state["static"] = None
            else:
                pk.append(f"    o += {expr_len}")
                up.append(f"        o += {expr_len}")

        for i, leaf in enumerate(self.leaves):
            seg = state["seg"]
            if leaf.kind == "scalar":
                seg.items.append((leaf.code, leaf.size, 1, f"v[{i}]", "scalar"))
            elif leaf.kind == "array":
                seg.items.append((leaf.code, leaf.size, leaf.n, f"*v[{i}]", "array"))
            elif leaf.kind == "string":
                pk.append(f"    b{i} = v[{i}].encode(); n{i} = len(b{i}) + 1")
                seg.items.append(("I", 4, 1, f"n{i}", None))
                flush()
                k = state["nseg"] - 1
                up.append(f"        n{i} = t{k}[-1]; q = {4 + state['static'] if state['static'] is not None else '4 + o'}")
                up.append(f"        s{i} = b[q:q + n{i} - 1].decode()")
                ret.append(f"s{i}")
                parts.extend([f"b{i}", "b'\\x00'"])
                go_dynamic(f"n{i}")
            else:      # sequence: count, then the elements at their own alignment
                pk.append(f"    c{i} = len(v[{i}])")
                if leaf.n:
                    pk.append(f"    if c{i} > {leaf.n}: raise CodecError("
                              f"'{leaf.path}: more than {leaf.n} elements')")
                seg.items.append(("I", 4, 1, f"c{i}", None))
                flush()
                k = state["nseg"] - 1
                up.append(f"        c{i} = t{k}[-1]")
                if state["static"] is not None:
                    pk.append(f"    o = {state['static']}")
                    up.append(f"        o = {state['static']}")
                    state["static"] = None
                a = leaf.size
                pk.append(f"    z{i} = -o % {a}; e{i} = b'\\x00' * z{i} + _pack('<%d{leaf.code}' % c{i}, *v[{i}])"
                          f"; o += len(e{i})")
                up.append(f"        o += -o % {a}; e{i} = _unpack_from('<%d{leaf.code}' % c{i}, b, 4 + o)"
                          f"; o += {a} * c{i}")
                parts.append(f"e{i}")
                ret.append(f"e{i}")
        flush()
        tail = ""
        if self.plain:       # rmw_fastrtps sizes fixed-size types to a multiple of 4
            n = 4 + state["static"]
            tail = f" + b'{chr(0) * (-n % 4)}'" if -n % 4 else ""
            tail = tail.replace(chr(0), "\\x00")
        pk.append(f"    return {' + '.join(parts)}{tail}")
        up.append(f"    except (_error, UnicodeDecodeError, IndexError) as e:")
        up.append(f"        raise CodecError('{self.type_name}: malformed CDR (%s)' % e) from None")
        up.append(f"    return {_concat(ret, sizes)}")
        # message object <-> values (tests, and the paths that are not hot)
        fm = ["def from_msg(m):", "    return (" + ", ".join(
            (f"tuple(m.{l.path})" if l.kind in ("array", "sequence") else f"m.{l.path}")
            for l in self.leaves) + ",)"]
        tm = ["def to_msg(v, m):"] + [
            (f"    m.{l.path} = list(v[{i}])" if l.kind in ("array", "sequence") else
             f"    m.{l.path} = v[{i}]") for i, l in enumerate(self.leaves)] + ["    return m"]
        self.source = "\n".join(pk + up + fm + tm) + "\n"
        exec(compile(self.source, f"<cdr {self.type_name}>", "exec"), env)
        self.pack, self.unpack = env["pack"], env["unpack"]
        self.from_msg = env["from_msg"]
        self._to_msg = env["to_msg"]

    def fixed(self, values: Sequence) -> "Fixed":
        """The layout of the messages whose strings are those of `values` (checked against
        pack on them: CodecError if they differ)."""
        return Fixed(self, values)

    def to_msg(self, values: Sequence, msg=None):
        """A message object holding the values (a new one unless msg is given)."""
        return self._to_msg(values, msg if msg is not None else self.msg_class())

    def encode(self, msg) -> bytes:
        return self.pack(self.from_msg(msg))

    def decode(self, data: bytes):
        return self.to_msg(self.unpack(data))


class Fixed:
    """A codec's messages with given strings as one struct, encapsulation included.

    With its strings fixed (a node's frame_id), every offset of a message is fixed: one
    Struct.pack of a prepared argument list, or one unpack_from, instead of the general
    pack/unpack (State: ~7 us -> ~1.5 us per tick). Arguments are the struct's: the
    encapsulation first, then each leaf's (an array's elements one by one, a string as its
    length with the NUL and its bytes with the NUL); `pos[leaf]` is a leaf's first one.
    unpack(data) is None unless data has exactly this layout (length, strings): then the
    general unpack is the way, and where it is not None it gives the general unpack's values.
    Sequences are not supported (their lengths vary)."""

    def __init__(self, codec: Codec, values: Sequence):
        fmt, off, pos, n = "<4s", 0, [], 1     # n: arguments so far (the encapsulation)
        self._strings = []            # (position of the bytes argument, expected bytes)

        def item(code, align, count):
            nonlocal fmt, off
            pad = -off % align
            fmt += "x" * pad + (f"{count}{code}" if count > 1 else code)
            off += pad + align * count

        for leaf, v in zip(codec.leaves, values):
            pos.append(n + (1 if leaf.kind == "string" else 0))
            if leaf.kind == "scalar":
                item(leaf.code, leaf.size, 1)
                n += 1
            elif leaf.kind == "array":
                item(leaf.code, leaf.size, leaf.n)
                n += leaf.n
            elif leaf.kind == "string":
                b = v.encode() + b"\x00"
                item("I", 4, 1)
                fmt += f"{len(b)}s"
                off += len(b)
                self._strings.append((n + 1, b))
                n += 2
            else:
                raise CodecError(f"{codec.type_name}.{leaf.path}: a sequence has no fixed layout")
        if codec.plain:      # rmw_fastrtps sizes fixed-size types to a multiple of 4 (as pack)
            fmt += "x" * (-(4 + off) % 4)
        self.codec, self.struct, self.pos = codec, struct.Struct(fmt), pos
        self.size = self.struct.size
        self._template = args = self.args(values)
        if self.struct.pack(*args) != codec.pack(values):
            raise CodecError(f"{codec.type_name}: the fixed layout does not pack as the codec")

    def args(self, values: Sequence = None) -> list:
        """The struct's argument list of these values (their strings must be the layout's;
        default: those it was made from)."""
        if values is None:
            return list(self._template)
        out = [ENCAPSULATION]
        for leaf, v in zip(self.codec.leaves, values):
            if leaf.kind == "array":
                out.extend(v)
            elif leaf.kind == "string":
                b = v.encode() + b"\x00"
                out.extend((len(b), b))
            else:
                out.append(v)
        if [out[p] for p, _ in self._strings] != [b for _, b in self._strings]:
            raise CodecError(f"{self.codec.type_name}: strings differ from the fixed layout's")
        return out

    def unpack(self, data: bytes):
        """The struct's values of data, or None if data is not of this layout."""
        if len(data) != self.size or data[:2] != b"\x00\x01":
            return None
        t = self.struct.unpack(data)
        for p, b in self._strings:
            if t[p] != b or t[p - 1] != len(b):
                return None
        return t


def type_name_of(msg_class) -> str:
    """'pkg/msg/Type' of a generated message class."""
    pkg, ns = msg_class.__module__.split(".")[:2]
    return f"{pkg}/{ns}/{msg_class.__name__}"


@lru_cache(maxsize=None)
def codec(type_or_class) -> Codec:
    """The codec of a type ('pkg/msg/Type' or its message class), checked against the
    installed RIHS01 hash: CodecError if the definition read here is not the installed one."""
    name = type_or_class if isinstance(type_or_class, str) else type_name_of(type_or_class)
    from ..bag.msgdef import type_hash as installed_hash
    c = Codec(name)
    installed = installed_hash(name)
    if installed != c.type_hash:
        raise CodecError(f"{name}: the definition read from the installed .msg files hashes to "
                         f"{c.type_hash}, the installed type is {installed or 'without a hash'}; "
                         "rebuild the messages (./setup) or fix tslip_vp.ros.cdr")
    return c


def check_endpoints(node, endpoints) -> None:
    """Compare each publisher's / subscription's codec hash with the hash its loaded type
    support announces on the graph (CodecError on a mismatch)."""
    for ep in endpoints:
        c = codec(ep.msg_type)
        name = node.resolve_topic_name(ep.topic_name) if hasattr(node, "resolve_topic_name") \
            else ep.topic_name
        infos = (node.get_publishers_info_by_topic(name) +
                 node.get_subscriptions_info_by_topic(name))
        mine = [i for i in infos if i.node_name == node.get_name()
                and i.node_namespace == node.get_namespace()]
        for info in mine:
            announced = str(info.topic_type_hash)
            if announced != c.type_hash:
                raise CodecError(f"{c.type_name} on '{name}': the type support announces "
                                 f"{announced}, the codec was generated for {c.type_hash}")
