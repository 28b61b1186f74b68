"""BagWriter: record CDR messages into a rosbag2-layout MCAP bag.

The bag is a folder holding metadata.yaml and <folder>_0.mcap, as rosbag2
writes it, so `ros2 bag`, Foxglove and rosbags open it without this project.
Crash safety: the open chunk is closed, written and flushed to the OS as soon as
its messages span `flush_interval_s` of log (simulation) time, so a kill -9 loses
at most that last interval (a message written late, older than that, is flushed
with the next message an interval newer than it). metadata.yaml is written at open (a killed run still
has one), rewritten after every flush with what that flush made durable (topics,
counts, time range: never more than the .mcap holds, so a tool that reads
metadata.yaml first is not misled after a crash) and at close.
"""

import os
from pathlib import Path

import mcap
from mcap.writer import CompressionType, Writer

from .errors import BagError
from .metadata import (PROVENANCE_RECORD, bag_metadata, check_qos, dump_metadata, dump_qos,
                       encode_provenance, write_metadata_yaml)
from .msgdef import schema_text, split_type, type_hash

_COMPRESSION = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                "none": CompressionType.NONE, None: CompressionType.NONE}


def _product_version():
    try:
        from tslip_vp import __version__
        return __version__
    except ImportError:
        return "unknown"


def refuse_existing(directory) -> None:
    """BagError unless directory is a new bag's place: absent, or an empty folder.
    An existing bag is never reused or overwritten."""
    d = Path(directory)
    if not d.exists():
        return
    if not d.is_dir():
        raise BagError(f"Cannot record to {d}: it already exists and is a file, not a folder "
                       "(a bag is a folder).")
    try:
        entries = [e.name for e in d.iterdir()]
    except OSError as e:
        raise BagError(f"Cannot record to {d}: {e.strerror}.") from None
    if "metadata.yaml" in entries or any(e.endswith(".mcap") for e in entries):
        raise BagError(f"Cannot record to {d}: it already exists and holds a bag, which is "
                       "never overwritten (choose a new name, or remove it).")
    if entries:
        raise BagError(f"Cannot record to {d}: it already exists and is a folder that is not "
                       "empty and holds no bag; choose a new or an "
                       "empty folder.")


def check_new_bag(directory) -> None:
    """Before anything starts: BagError (one sentence) unless a bag can be recorded at
    directory: refuse_existing, and the folder can be created and written (tried with a
    probe file; whatever the try created is removed again)."""
    d = Path(directory)
    refuse_existing(d)
    created = []
    try:
        p = d
        while not p.exists():
            created.append(p)
            p = p.parent
        if not p.is_dir():
            raise BagError(f"Cannot record to {d}: {p} is a file, not a folder.")
        for c in reversed(created):
            c.mkdir()
        probe = d / ".tslip_vp_write_probe"
        with open(probe, "wb") as f:
            f.write(b"probe")
        probe.unlink()
    except OSError as e:
        raise BagError(f"Cannot record to {d}: the folder cannot be created or written "
                       f"there ({e.strerror}: {e.filename}).") from None
    finally:
        for c in created:          # deepest first
            try:
                c.rmdir()
            except OSError:
                pass


class BagWriter:
    """Write one bag directory. Use as a context manager or call close()."""

    def __init__(self, path_dir, provenance: dict, flush_interval_s=1.0, compression="zstd",
                 chunk_size=1024 * 1024, fsync=False):
        if compression not in _COMPRESSION:
            raise BagError(f"Unknown compression '{compression}' (use zstd, lz4 or none).")
        if flush_interval_s is not None and flush_interval_s <= 0:
            raise BagError("flush_interval_s must be positive (or None to flush only at close).")
        self._custom_data = encode_provenance(provenance)
        self.directory = Path(path_dir)
        refuse_existing(self.directory)
        # rosbag2 names the single file after the folder.
        self.file_name = f"{self.directory.name}_0.mcap"
        self.path = self.directory / self.file_name
        self._interval_ns = None if flush_interval_s is None else int(flush_interval_s * 1e9)
        self._fsync = fsync
        self._topics = {}    # name -> dict(name, type, qos, type_hash, count, channel)
        self._schemas = {}   # type name -> schema id
        self._start = self._end = None
        self._chunk_min = self._chunk_max = None   # log time range of the open chunk
        self.flushed_count = 0    # messages handed to the OS by the last flush
        self._closed = False
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            self._file = open(self.path, "wb")
        except OSError as e:
            raise BagError(f"Cannot create the bag {self.path}: {e.strerror}.") from None
        self._mcap = Writer(self._file, chunk_size=chunk_size,
                            compression=_COMPRESSION[compression])
        self._mcap.start(profile="ros2",
                         library=f"tslip_vp {_product_version()}, mcap-python {mcap.__version__}")
        self._mcap.add_metadata(PROVENANCE_RECORD, self._custom_data)
        # rosbag2 writes its metadata record at open and at close; readers use the last.
        self._write_rosbag2_record()
        self._sync()
        write_metadata_yaml(self.directory, self._metadata(), self._fsync)

    # -- public API ----------------------------------------------------------
    def add_topic(self, topic: str, type_name: str, qos, definition=None, topic_type_hash=None):
        """Declare a topic. qos: one offered profile (dict of the nine rosbag2 keys) or a list.

        definition / topic_type_hash default to what the ament index holds for type_name.
        """
        self._check_open()
        if not topic.startswith("/"):
            raise BagError(f"Topic '{topic}' must be fully qualified (start with '/').")
        if topic in self._topics:
            raise BagError(f"Topic {topic} was already added to the bag.")
        package, namespace, name = split_type(type_name)
        type_name = f"{package}/{namespace}/{name}"
        profiles = [check_qos(q) for q in (qos if isinstance(qos, list) else [qos])]
        if type_name not in self._schemas:
            text = schema_text(type_name) if definition is None else definition
            self._schemas[type_name] = self._mcap.register_schema(
                name=type_name, encoding="ros2msg", data=text.encode("utf-8"))
        digest = type_hash(type_name) if topic_type_hash is None else topic_type_hash
        channel = self._mcap.register_channel(
            topic=topic, message_encoding="cdr", schema_id=self._schemas[type_name],
            metadata={"offered_qos_profiles": dump_qos(profiles), "topic_type_hash": digest})
        self._topics[topic] = {"name": topic, "type": type_name, "qos": profiles,
                               "type_hash": digest, "count": 0, "channel": channel}
        # (metadata.yaml lists it from the next flush on: its channel record is in the chunk)

    def write(self, topic: str, cdr_bytes, log_time_ns: int, publish_time_ns=None):
        """Append one serialized message; log_time_ns is simulation time in ns."""
        t = self._topics.get(topic)
        if t is None or self._closed:
            self._check_open()
            raise BagError(f"Topic {topic} was not added to the bag before writing to it.")
        log_time_ns = int(log_time_ns)
        publish_time_ns = log_time_ns if publish_time_ns is None else int(publish_time_ns)
        if log_time_ns < 0 or publish_time_ns < 0:
            raise BagError(f"Message times must not be negative (log {log_time_ns} ns, "
                           f"publish {publish_time_ns} ns on {topic}).")
        self._mcap.add_message(channel_id=t["channel"], log_time=log_time_ns,
                               data=bytes(cdr_bytes), publish_time=publish_time_ns)
        t["count"] += 1
        self._start = log_time_ns if self._start is None else min(self._start, log_time_ns)
        self._end = log_time_ns if self._end is None else max(self._end, log_time_ns)
        if self._interval_ns is None:
            return
        # Flushed once the open chunk's messages span flush_interval of log time, in
        # whatever order they come: a message taken late (a sparse topic, after newer
        # states) is flushed with the first message an interval newer than it. abs span:
        # a jump back in time (a simulation reset) does not postpone the flush either.
        if self._chunk_min is None:
            self._chunk_min = self._chunk_max = log_time_ns
        else:
            self._chunk_min = min(self._chunk_min, log_time_ns)
            self._chunk_max = max(self._chunk_max, log_time_ns)
        if self._chunk_max - self._chunk_min >= self._interval_ns:
            self.flush()

    def add_metadata(self, name: str, data: dict):
        """An extra MCAP Metadata record (string to string map)."""
        self._check_open()
        self._mcap.add_metadata(name, {str(k): str(v) for k, v in data.items()})

    def flush(self):
        """Close the open chunk and hand everything to the OS (and the disk if fsync)."""
        self._check_open()
        self._mcap.flush()  # finishes the chunk and its message indexes, flushes the stream
        self._sync()
        self._chunk_min = None
        self.flushed_count = self.message_count
        # after the data: metadata.yaml never claims more than the file holds
        write_metadata_yaml(self.directory, self._metadata(), self._fsync)

    def close(self):
        if self._closed:
            return
        try:
            self._write_rosbag2_record()
            self._mcap.finish()  # last chunk, summary, footer
            self._sync()
            self.flushed_count = self.message_count
        finally:
            self._file.close()
            self._closed = True
        write_metadata_yaml(self.directory, self._metadata(), self._fsync)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()  # a bag closed on an exception is still complete up to that point

    @property
    def message_count(self):
        return sum(t["count"] for t in self._topics.values())

    # -- internals -------------------------------------------------------------
    def _check_open(self):
        if self._closed:
            raise BagError(f"The bag {self.directory} is already closed.")

    def _sync(self):
        self._file.flush()
        if self._fsync:
            os.fsync(self._file.fileno())

    def _metadata(self):
        return bag_metadata(self.file_name, list(self._topics.values()),
                            self._start or 0, self._end or 0, self._custom_data)

    def _write_rosbag2_record(self):
        self._mcap.add_metadata("rosbag2", {"serialized_metadata": dump_metadata(self._metadata())})
