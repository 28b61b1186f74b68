"""rosbag2 bag metadata (metadata.yaml, version 9) and the QoS/provenance encodings in it."""

import json
import os

import yaml

from .errors import BagError

METADATA_VERSION = 9
ROS_DISTRO = "jazzy"
PROVENANCE_RECORD = "tslip_vp"  # name of the MCAP Metadata record holding the provenance

# rmw's infinite duration as rosbag2 Jazzy writes it.
INFINITE = {"sec": 9223372036, "nsec": 854775807}
QOS_WORDS = {  # the words rmw_qos_*_to_str produces, which version 9 stores
    "history": {"system_default", "keep_last", "keep_all", "unknown"},
    "reliability": {"system_default", "reliable", "best_effort", "best_available", "unknown"},
    "durability": {"system_default", "transient_local", "volatile", "best_available", "unknown"},
    "liveliness": {"system_default", "automatic", "manual_by_topic", "best_available", "unknown"},
}
QOS_KEYS = ("history", "depth", "reliability", "durability", "deadline", "lifespan",
            "liveliness", "liveliness_lease_duration", "avoid_ros_namespace_conventions")


def default_qos(depth=10, reliability="reliable", durability="volatile", history="keep_last"):
    """An offered QoS profile in rosbag2's form (rclpy's defaults unless told otherwise)."""
    return {"history": history, "depth": depth, "reliability": reliability,
            "durability": durability, "deadline": dict(INFINITE), "lifespan": dict(INFINITE),
            "liveliness": "automatic", "liveliness_lease_duration": dict(INFINITE),
            "avoid_ros_namespace_conventions": False}


def check_qos(qos: dict) -> dict:
    """Validate one offered QoS profile; returns it with its keys in rosbag2's order."""
    if not isinstance(qos, dict) or set(qos) != set(QOS_KEYS):
        got = sorted(qos) if isinstance(qos, dict) else type(qos).__name__
        raise BagError(f"A QoS profile needs exactly the keys {list(QOS_KEYS)}, got {got}.")
    for key, words in QOS_WORDS.items():
        if qos[key] not in words:
            raise BagError(f"QoS {key} '{qos[key]}' is not one of {sorted(words)}.")
    for key in ("deadline", "lifespan", "liveliness_lease_duration"):
        d = qos[key]
        if not (isinstance(d, dict) and set(d) == {"sec", "nsec"}):
            raise BagError(f"QoS {key} must be a {{sec, nsec}} map, got {d!r}.")
    if not isinstance(qos["depth"], int) or qos["depth"] < 0:
        raise BagError(f"QoS depth must be a non-negative integer, got {qos['depth']!r}.")
    return {k: qos[k] for k in QOS_KEYS}


def dump_qos(profiles: list) -> str:
    """offered_qos_profiles as the YAML string rosbag2 puts in channel metadata."""
    return yaml.safe_dump(profiles, sort_keys=False, default_flow_style=False)


# Provenance is a nested dict, but MCAP metadata and rosbag2 custom_data are
# string-to-string maps: each top-level value is stored as JSON, losslessly.
def encode_provenance(provenance: dict) -> dict:
    try:
        return {str(k): json.dumps(v, sort_keys=True) for k, v in provenance.items()}
    except (TypeError, ValueError) as e:
        raise BagError(f"The provenance must be JSON-serialisable: {e}.") from None


def decode_provenance(data: dict) -> dict:
    out = {}
    for k, v in (data or {}).items():
        try:
            out[k] = json.loads(v)
        except (TypeError, ValueError):
            out[k] = v  # written by someone else: keep the raw string
    return out


def bag_metadata(file_name, topics, start_ns, end_ns, custom_data):
    """The rosbag2 BagMetadata map (version 9), without the file's wrapper key.

    topics: list of dicts with name, type, qos (list of profiles), type_hash, count.
    """
    count = sum(t["count"] for t in topics)
    start = start_ns if count else 0
    duration = (end_ns - start_ns) if count else 0
    return {
        "version": METADATA_VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": count,
        "topics_with_message_count": [{
            "topic_metadata": {
                "name": t["name"], "type": t["type"], "serialization_format": "cdr",
                "offered_qos_profiles": t["qos"], "type_description_hash": t["type_hash"],
            },
            "message_count": t["count"],
        } for t in topics],
        # Chunk compression lives inside the MCAP file; rosbag2's file/message modes are off.
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [file_name],
        "files": [{"path": file_name, "starting_time": {"nanoseconds_since_epoch": start},
                   "duration": {"nanoseconds": duration}, "message_count": count}],
        "custom_data": custom_data or None,
        "ros_distro": ROS_DISTRO,
    }


# libyaml's emitter when PyYAML has it: the same text, ~15x faster on the long provenance
# strings (metadata.yaml is rewritten at every flush)
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def dump_metadata(meta: dict) -> str:
    return yaml.dump(meta, Dumper=_DUMPER, sort_keys=False, default_flow_style=False)


def write_metadata_yaml(directory, meta: dict, fsync=False):
    """Write metadata.yaml atomically: a reader never sees half a file."""
    path = os.path.join(directory, "metadata.yaml")
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(dump_metadata({"rosbag2_bagfile_information": meta}))
        f.flush()
        if fsync:
            os.fsync(f.fileno())
    os.replace(tmp, path)
