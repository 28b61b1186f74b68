"""Message definitions as rosbag2 stores them in MCAP schemas.

rosbag2 (Jazzy, LocalMessageDefinitionSource) stores, per message type, the
installed .msg text followed by each dependency once, depth-first, in
alphabetical order, each preceded by a line of 80 '=' and a `MSG: pkg/Type`
line naming the type as the field spells it (relative names get the package of
the message that uses them). We rebuild exactly that text from the ament index,
so readers (rosbags, mcap_ros2, Foxglove) can decode without our code.
"""

import json
import os
import re
from functools import lru_cache
from pathlib import Path

from .errors import BagError

DELIMITER = "=" * 80
# Every builtin a .msg field may use; bounded strings (string<=N) reduce to these.
PRIMITIVE_TYPES = frozenset({
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16",
    "uint16", "int32", "uint32", "int64", "uint64", "string", "wstring",
})
_NAME = r"[A-Za-z][A-Za-z0-9_]*"
_TYPE_RE = re.compile(rf"^({_NAME})/(?:({_NAME})/)?({_NAME})$")


def split_type(type_name: str) -> tuple:
    """'pkg/msg/Type' or 'pkg/Type' -> ('pkg', 'msg', 'Type')."""
    m = _TYPE_RE.match(type_name)
    if not m:
        raise BagError(f"'{type_name}' is not a ROS message type name (expected pkg/msg/Type).")
    return m.group(1), m.group(2) or "msg", m.group(3)


def _share_dir(package: str) -> Path:
    # Imported lazily: a reader of existing bags needs no ament index.
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    try:
        return Path(get_package_share_directory(package))
    except (PackageNotFoundError, LookupError, ValueError) as e:
        raise BagError(f"Cannot find the message package '{package}' in the ament index "
                       f"(searched AMENT_PREFIX_PATH={os.environ.get('AMENT_PREFIX_PATH', '')!r}).") from None


@lru_cache(maxsize=None)
def _interface_file(type_name: str, suffix: str) -> str:
    package, namespace, name = split_type(type_name)
    path = _share_dir(package) / namespace / f"{name}{suffix}"
    try:
        # Bytes as installed: rosbag2 copies the file verbatim (comments, whitespace).
        return path.read_bytes().decode("utf-8")
    except OSError:
        raise BagError(f"The definition of {type_name} is not installed: {path} is missing.") from None


def field_type_names(text: str, package: str) -> set:
    """The non-builtin types the fields of a .msg text use, as rosbag2 names them."""
    names = set()
    for line in text.splitlines():
        tokens = line.split(None, 1)
        if len(tokens) < 2 or tokens[0].startswith("#"):
            continue  # blank, comment, or not a field line
        base = tokens[0].split("[", 1)[0].split("<=", 1)[0]  # drop array and string bounds
        if base in PRIMITIVE_TYPES:
            continue
        names.add(base if "/" in base else f"{package}/{base}")
    return names


def schema_text(type_name: str) -> str:
    """The `ros2msg` schema text rosbag2 writes for type_name ('pkg/msg/Type')."""
    seen = set()

    def expand(name: str) -> str:
        text = _interface_file(name, ".msg")
        parts = [text]
        for dep in sorted(field_type_names(text, split_type(name)[0])):
            if dep not in seen:
                seen.add(dep)
                parts.append(f"\n{DELIMITER}\nMSG: {dep}\n{expand(dep)}")
        return "".join(parts)

    return expand(type_name)


def type_hash(type_name: str) -> str:
    """The RIHS01 type hash rosidl installed in share/pkg/msg/Type.json ('' if none)."""
    package, namespace, name = split_type(type_name)
    try:
        doc = json.loads(_interface_file(type_name, ".json"))
    except BagError:
        return ""  # interfaces built before Jazzy have no hash; rosbag2 then writes ''
    full = f"{package}/{namespace}/{name}"
    for entry in doc.get("type_hashes", []):
        if entry.get("type_name") == full:
            return entry.get("hash_string", "")
    return ""
