"""Read bags written by BagWriter (or rosbag2), recover cut-short ones, repair them.

A complete bag is read through its summary and indexes. A bag whose writer was
killed has no summary or footer: it is then scanned front to back and every
complete chunk is recovered; the first incomplete record marks the end.
Everything a user can get wrong (missing path, empty or foreign file, a cut
beyond recovery) raises BagError with a sentence, never a traceback.
"""

import io
import struct
from dataclasses import dataclass
from pathlib import Path

import yaml
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import SeekingReader
from mcap.records import Channel, Chunk, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk
from zstandard import ZstdError

from .errors import BagError
from .metadata import PROVENANCE_RECORD, decode_provenance

MAGIC = b"\x89MCAP0\r\n"
_RECORD_HEAD = struct.Struct("<BQ")  # opcode, body length
# Errors the mcap library (or zstd/lz4 underneath) raises on damaged data.
_DATA_ERRORS = (McapError, ZstdError, ValueError, struct.error, EOFError, KeyError, IndexError,
                UnicodeDecodeError, RuntimeError)


@dataclass(frozen=True)
class Topic:
    name: str
    type: str
    count: int
    qos: list          # offered QoS profiles, as rosbag2 records them
    type_hash: str
    definition: str    # the ros2msg schema text stored in the bag


class Bag:
    """An opened bag: topics, provenance, time range, and messages(). Holds no open file."""

    def __init__(self, path, directory, topics, provenance, start_ns, end_ns, recovered, report,
                 chunk_count, in_order=True):
        self.path, self.directory = path, directory
        self.topics, self.provenance = topics, provenance
        self.start_ns, self.end_ns = start_ns, end_ns
        self.recovered, self.report = recovered, report
        self.chunk_count = chunk_count
        self._in_order = in_order

    @property
    def message_count(self):
        return sum(t.count for t in self.topics.values())

    def messages(self, topics=None):
        """Yield (topic, type, log_time_ns, cdr_bytes) in log-time order."""
        for topic, type_name, log_time, data, _ in self.records(topics):
            yield topic, type_name, log_time, data

    def records(self, topics=None):
        """Like messages(), with publish_time_ns as a fifth item."""
        wanted = None if topics is None else set([topics] if isinstance(topics, str) else topics)
        try:
            if self.recovered:
                yield from self._scanned_records(wanted)
            else:
                yield from self._indexed_records(wanted)
        except _DATA_ERRORS as e:
            raise BagError(f"{self.path} is damaged and could not be read to the end: {e}.") from None
        except OSError as e:
            raise BagError(f"Cannot read the bag file {self.path}: {e.strerror}.") from None

    def _indexed_records(self, wanted):
        with open(self.path, "rb") as f:
            reader = SeekingReader(f, validate_crcs=True)
            for schema, channel, msg in reader.iter_messages(topics=wanted, log_time_order=True):
                yield (channel.topic, schema.name if schema else "", msg.log_time, msg.data,
                       msg.publish_time)

    def _scanned_records(self, wanted):
        scan = _Scan(self.path)
        out = (r for r in scan.messages() if wanted is None or r[0] in wanted)
        # Our writer's chunks follow log time, so a scan is usually in order already;
        # otherwise sort in memory (stable: ties keep file order).
        yield from out if self._in_order else sorted(out, key=lambda r: r[2])

    def __repr__(self):
        return f"Bag({str(self.path)!r}, {self.message_count} messages, recovered={self.recovered})"


def _n(count, word):
    return f"{count} {word}" if count == 1 else f"{count} {word}s"


def _seconds(ns):
    return "-" if ns is None else f"{ns / 1e9:.3f}"


def _parse_qos(channel):
    try:
        profiles = yaml.safe_load(channel.metadata.get("offered_qos_profiles", "")) or []
        return profiles if isinstance(profiles, list) else []
    except yaml.YAMLError:
        return []


def _topic(channel, schema, count):
    return Topic(name=channel.topic, type=schema.name if schema else "", count=count,
                 qos=_parse_qos(channel), type_hash=channel.metadata.get("topic_type_hash", ""),
                 definition=schema.data.decode("utf-8", "replace") if schema else "")


# -- locating the file -----------------------------------------------------------
def _locate(path):
    """(mcap file, bag directory or None) for a bag folder or an .mcap file."""
    path = Path(path)
    if not path.exists():
        raise BagError(f"There is no bag at {path}: the path does not exist.")
    if not path.is_dir():
        return path, None
    meta = path / "metadata.yaml"
    if meta.is_file():
        try:
            info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
            names = info["relative_file_paths"]
        except (yaml.YAMLError, OSError, TypeError, KeyError):
            names = None  # an unreadable metadata.yaml: find the file ourselves
        if names:
            if len(names) > 1:
                raise BagError(f"The bag {path} is split into {len(names)} files; "
                               "split bags are not supported.")
            file = path / Path(names[0]).name
            if not file.is_file():
                raise BagError(f"The bag {path} lists {file.name} in metadata.yaml, "
                               "but that file is missing.")
            return file, path
    files = sorted(path.glob("*.mcap"))
    if not files:
        raise BagError(f"The folder {path} holds no .mcap file, so it is not an MCAP bag.")
    if len(files) > 1:
        raise BagError(f"The folder {path} holds several .mcap files "
                       f"({', '.join(f.name for f in files)}); split bags are not supported.")
    return files[0], path


# -- scanning a file that may be cut short ------------------------------------------
class _Scan:
    """One pass over the top-level records, trusting nothing after the first incomplete one.

    Iterate .events() (or .messages()); afterwards the attributes say how the file ended.
    """

    def __init__(self, path):
        self.path = path
        self.chunks = self.bad_chunks = self.orphans = 0
        self.data_complete = False    # reached DataEnd or the footer
        self.lost_bytes = 0           # bytes of an incomplete record at the end
        self.header_seen = False
        self.channels, self.schemas, self.metadata = {}, {}, {}

    def _framed(self, f, size):
        f.seek(len(MAGIC))
        while True:
            head = f.read(_RECORD_HEAD.size)
            if len(head) < _RECORD_HEAD.size:
                self.lost_bytes = len(head)
                return
            opcode, length = _RECORD_HEAD.unpack(head)
            if opcode == 0 or length > size - f.tell():
                self.lost_bytes = size - f.tell() + len(head)  # cut short (or garbage)
                return
            yield opcode, f.read(length)

    def events(self):
        """Yield the Schema, Channel, Metadata and Message records of complete records."""
        with open(self.path, "rb") as f:
            size = f.seek(0, io.SEEK_END)
            for opcode, body in self._framed(f, size):
                stream = ReadDataStream(io.BytesIO(body))
                if opcode == Opcode.HEADER:
                    self.header_seen = True
                elif opcode in (Opcode.DATA_END, Opcode.FOOTER):
                    self.data_complete = True
                    return  # only the summary follows: indexes we rebuild anyway
                elif opcode == Opcode.CHUNK:
                    try:
                        records = breakup_chunk(Chunk.read(stream), validate_crc=True)
                    except _DATA_ERRORS:
                        self.bad_chunks += 1  # framing is intact, so the next record is fine
                        continue
                    self.chunks += 1
                    yield from records
                elif opcode == Opcode.SCHEMA:
                    yield Schema.read(stream)
                elif opcode == Opcode.CHANNEL:
                    yield Channel.read(stream)
                elif opcode == Opcode.MESSAGE:
                    yield Message.read(stream, len(body))
                elif opcode == Opcode.METADATA:
                    yield Metadata.read(stream)

    def messages(self):
        """(topic, type, log_time, data, publish_time) in file order."""
        for rec in self.events():
            if isinstance(rec, Schema):
                self.schemas[rec.id] = rec
            elif isinstance(rec, Channel):
                self.channels[rec.id] = rec
            elif isinstance(rec, Metadata):
                self.metadata[rec.name] = rec.metadata
            elif isinstance(rec, Message):
                channel = self.channels.get(rec.channel_id)
                if channel is None:
                    self.orphans += 1  # its channel was in a damaged chunk
                    continue
                schema = self.schemas.get(channel.schema_id)
                yield (channel.topic, schema.name if schema else "", rec.log_time, rec.data,
                       rec.publish_time)


def _open_scanned(file, directory):
    scan = _Scan(file)
    counts, start, end, in_order, last = {}, None, None, True, None
    try:
        for topic, _, t, _, _ in scan.messages():
            counts[topic] = counts.get(topic, 0) + 1
            start = t if start is None else min(start, t)
            end = t if end is None else max(end, t)
            in_order = in_order and (last is None or t >= last)
            last = t
    except _DATA_ERRORS as e:
        raise BagError(f"{file} is damaged outside its chunks and cannot be scanned: {e}.") from None
    if not scan.header_seen:
        raise BagError(f"{file} has no complete MCAP header (it is cut short or damaged there): "
                       "nothing can be recovered.")
    if not counts:
        raise BagError(f"{file} was cut short before its first chunk of messages was complete: "
                       "no messages can be recovered.")
    by_name = {c.topic: c for c in scan.channels.values()}
    topics = {name: _topic(c, scan.schemas.get(c.schema_id), counts.get(name, 0))
              for name, c in by_name.items()}
    n = sum(counts.values())
    if scan.data_complete:
        ending = "its data section is complete, only the summary and footer were lost"
    elif scan.lost_bytes:
        ending = f"the last {scan.lost_bytes} bytes (an unfinished chunk) were lost"
    else:
        ending = "it ends on a record boundary, so only data the writer had not yet flushed was lost"
    extra = ""
    if scan.bad_chunks:
        extra += f" {_n(scan.bad_chunks, 'damaged chunk')} skipped."
    if scan.orphans:
        extra += f" {_n(scan.orphans, 'message')} without a channel record dropped."
    report = (f"{file} was not closed properly (no summary or footer): recovered "
              f"{_n(n, 'message')} on {_n(len(counts), 'topic')} from "
              f"{_n(scan.chunks, 'complete chunk')}, log time "
              f"{_seconds(start)} to {_seconds(end)} s; {ending}.{extra}")
    provenance = decode_provenance(scan.metadata.get(PROVENANCE_RECORD)
                                   or _custom_data(directory))
    return Bag(file, directory, topics, provenance, start, end, True, report, scan.chunks, in_order)


def _custom_data(directory):
    try:
        info = yaml.safe_load((Path(directory) / "metadata.yaml").read_text())
        return info["rosbag2_bagfile_information"].get("custom_data") or {}
    except (TypeError, OSError, KeyError, AttributeError, yaml.YAMLError):
        return {}


def _open_indexed(file, directory):
    """The Bag from the summary, or None when there is no usable summary."""
    with open(file, "rb") as f:
        f.seek(-min(len(MAGIC), f.seek(0, io.SEEK_END)), io.SEEK_END)
        if f.read() != MAGIC:
            return None  # no closing magic: the writer never finished
        f.seek(0)
        try:
            reader = SeekingReader(f)
            summary = reader.get_summary()
            if summary is None or summary.statistics is None:
                return None
            meta = {m.name: m.metadata for m in reader.iter_metadata()}
        except _DATA_ERRORS + (OSError,):  # OSError: a file too short to seek back a footer
            return None
    stats = summary.statistics
    topics = {c.topic: _topic(c, summary.schemas.get(c.schema_id),
                              stats.channel_message_counts.get(c.id, 0))
              for c in summary.channels.values()}
    empty = stats.message_count == 0
    start, end = (None, None) if empty else (stats.message_start_time, stats.message_end_time)
    report = (f"{file}: a complete bag, {_n(stats.message_count, 'message')} on "
              f"{_n(len(topics), 'topic')}, "
              f"log time {_seconds(start)} to {_seconds(end)} s.")
    provenance = decode_provenance(meta.get(PROVENANCE_RECORD) or _custom_data(directory))
    return Bag(file, directory, topics, provenance, start, end, False, report,
               len(summary.chunk_indexes))


def open_bag(path) -> Bag:
    """Open a bag folder or .mcap file; a cut-short file is recovered (bag.recovered)."""
    file, directory = _locate(path)
    try:
        with open(file, "rb") as f:
            magic = f.read(len(MAGIC))
    except OSError as e:
        raise BagError(f"Cannot read the bag file {file}: {e.strerror}.") from None
    if not magic:
        raise BagError(f"The bag file {file} is empty (0 bytes): the recorder stopped before "
                       "writing anything.")
    if magic != MAGIC:
        raise BagError(f"{file} is not an MCAP file: it does not start with the MCAP magic bytes.")
    return _open_indexed(file, directory) or _open_scanned(file, directory)


def repair(src, dst) -> str:
    """Rewrite the bag at src (complete or cut short) into a complete bag folder at dst.

    Returns a sentence saying what was recovered and written.
    """
    from .writer import BagWriter  # the writer needs the ament index only for new types

    bag = open_bag(src)
    dst = Path(dst)
    if dst.resolve() in (bag.path.resolve(), (bag.directory or bag.path).resolve()):
        raise BagError("repair needs a new destination; it never overwrites the damaged bag.")
    # No time-based flushing: the copy is written at once and closed properly.
    with BagWriter(dst, bag.provenance, flush_interval_s=None) as out:
        for t in bag.topics.values():
            out.add_topic(t.name, t.type, t.qos, definition=t.definition, topic_type_hash=t.type_hash)
        out.add_metadata("tslip_vp_repair", {"source": str(bag.path), "report": bag.report})
        for topic, _, log_time, data, publish_time in bag.records():
            out.write(topic, data, log_time, publish_time)
        written = out.message_count
    return f"{bag.report} Wrote a complete bag with {_n(written, 'message')} to {dst}."


def repair_in_place(path) -> str:
    """Rewrite a cut-short bag folder as a complete bag at its own path (what bringup does
    after its recorder died). The complete copy is written beside it first (a hidden
    folder in the same parent) and then swapped in by two renames; the cut-short original
    is deleted only after that. Returns repair()'s sentence; a complete bag is left as is."""
    import shutil
    import tempfile

    bag = open_bag(path)
    if not bag.recovered:
        return bag.report
    if bag.directory is None:
        raise BagError(f"{bag.path} is a single .mcap file: repair it to a new folder "
                       "(tslip-vp bag repair SRC DST).")
    directory = Path(bag.directory)
    try:
        work = Path(tempfile.mkdtemp(prefix=f".{directory.name}.repair-", dir=directory.parent))
    except OSError as e:
        raise BagError(f"Cannot repair {directory} beside it: {e.strerror}.") from None
    fixed, cut = work / directory.name, work / "cut"   # the file keeps rosbag2's name
    try:
        sentence = repair(directory, fixed)
        directory.rename(cut)
        try:
            fixed.rename(directory)
        except OSError:
            cut.rename(directory)
            raise
    except OSError as e:
        shutil.rmtree(fixed, ignore_errors=True)
        try:
            work.rmdir()       # not if the original could not be moved back: it is in there
        except OSError:
            pass
        raise BagError(f"Cannot repair {directory} in place: {e.strerror}.") from None
    except BagError:
        shutil.rmtree(work, ignore_errors=True)
        raise
    shutil.rmtree(work, ignore_errors=True)
    return sentence.replace(str(fixed), str(directory))
