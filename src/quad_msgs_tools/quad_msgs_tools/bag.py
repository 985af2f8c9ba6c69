"""rosbag2 writing and streaming reading with ``rosbags``, robust to crashed writers.

Writing (:class:`BagWriter`) uses ``rosbags.rosbag2.Writer`` with MCAP storage by
default (SQLite3 as an option). Memory is bounded: ``rosbags`` keeps at most one
pending MCAP chunk (<= 1 MiB) plus a small index entry per chunk. :meth:`BagWriter.flush`
(called every ``flush_period_s`` by :meth:`~BagWriter.write`) pushes everything written
so far to the operating system, so a writer killed with SIGKILL loses at most the last
flush period:

- MCAP: the pending chunk is closed and written and the file object flushed. A killed
  writer leaves an ``.mcap`` without summary and footer and no ``metadata.yaml``;
  ``rosbags`` refuses both, so :class:`BagReader` falls back to the ``mcap`` library's
  non-seeking :class:`mcap.stream_reader.StreamReader` and reads up to the last complete
  record.
- SQLite3: the database runs in WAL mode and each flush commits and checkpoints, so the
  main ``.db3`` file always holds a consistent state as of the last flush (the reader
  opens it ``immutable``, i.e. it ignores an uncheckpointed WAL). A missing
  ``metadata.yaml`` is bypassed by reading the ``.db3`` directly.

Compression (``compression='zstd' | 'lz4' | 'none'``) is done as rosbag2 does it:

- MCAP: each chunk is compressed (``zstd`` or ``lz4``, the MCAP chunk compression of
  rosbag2's MCAP storage presets); ``metadata.yaml`` then says ``compression_mode: ''``
  as rosbag2 does, since the storage itself is compressed. A killed writer leaves every
  closed chunk readable, compressed or not.
- SQLite3: ``zstd`` is rosbag2's per-file mode: the ``.db3`` is written uncompressed
  (so a killed writer leaves a readable database) and compressed into ``.db3.zstd``
  when the bag is closed (``compression_mode: file``). rosbag2 has no lz4 compressor,
  and its per-message mode saves only 28 % on the suite's 100-300 byte messages at
  about nine times the write cost (docs/review.md), so neither is offered for SQLite3.

:func:`repair_bag` turns such a bag into a normal one (rewritten MCAP with footer and
index, or checkpointed database, plus a regenerated ``metadata.yaml``).

Reading (:class:`BagReader`) streams ``(topic, t_ns, message)`` in log-time order with
topic filters, decoding with the ``rosbags`` Jazzy typestore or handing raw CDR bytes.
"""

import os
import shutil
import sqlite3
import struct
import tempfile
import time
from collections import namedtuple
from pathlib import Path

import numpy as np
from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                QosReliability, QosTime)
from rosbags.rosbag2 import CompressionFormat, CompressionMode, Reader, StoragePlugin, Writer
from rosbags.rosbag2.errors import ReaderError, WriterError
from rosbags.typesys import Stores, get_typestore

__all__ = ["BagError", "BagWriter", "decode_cdr", "BagReader", "TopicInfo", "repair_bag",
           "normalize_msgtype", "typestore", "bag_qos", "COMPRESSIONS"]

#: Values of the ``compression`` option of :class:`BagWriter` (and of ``quad-record``).
COMPRESSIONS = ("zstd", "lz4", "none")

_ZSTD_MAGIC = b"\x28\xb5\x2f\xfd"

TopicInfo = namedtuple("TopicInfo", "msgtype count")

_TYPESTORE = None


def typestore():
    """The shared ``rosbags`` typestore for ROS 2 Jazzy (built once)."""
    global _TYPESTORE
    if _TYPESTORE is None:
        _TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
    return _TYPESTORE


_RCLPY_CLASSES = {}


def decode_cdr(data, msgtype):
    """Decode CDR bytes of ``msgtype`` (``pkg/msg/Type``) into a message object.

    ``rosbags`` is tried first (fast, no ROS needed). Buffers serialized by rclpy carry
    trailing padding that ``rosbags`` rejects as a size mismatch; those are decoded with
    ``rclpy.serialization.deserialize_message`` into an rclpy message, which has the same
    field names.

    Raises
    ------
    BagError
        Neither decoder accepts the bytes.
    """
    try:
        return typestore().deserialize_cdr(data, msgtype)
    except Exception as first:
        cls = _RCLPY_CLASSES.get(msgtype)
        try:
            if cls is None:
                import importlib
                pkg, _, name = msgtype.split("/")
                cls = getattr(importlib.import_module(f"{pkg}.msg"), name)
                _RCLPY_CLASSES[msgtype] = cls
            from rclpy.serialization import deserialize_message
            return deserialize_message(bytes(data), cls)
        except Exception:
            raise BagError(f"cannot decode {msgtype}: {first}") from None


class _FallBack(Exception):
    """Internal: the fast chunk path cannot read this file; use the generic one."""


class BagError(RuntimeError):
    """A bag cannot be written or read; the message says why and what was read."""


def normalize_msgtype(msgtype):
    """``'sensor_msgs/JointState'`` or ``'sensor_msgs/msg/JointState'`` -> the latter.

    Raises
    ------
    BagError
        Malformed name or a type the Jazzy typestore does not know.
    """
    parts = str(msgtype).split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3 or not all(parts):
        raise BagError(f"malformed message type {msgtype!r}; use 'pkg/msg/Type'")
    name = "/".join(parts)
    if name not in typestore().types:
        raise BagError(f"message type {name!r} is unknown to the ROS 2 Jazzy typestore")
    return name


def _serialize(msg, msgtype):
    """CDR bytes of a rosbags dataclass or an rclpy message."""
    if type(msg).__module__.startswith("rosbags"):
        return bytes(typestore().serialize_cdr(msg, msgtype))
    from rclpy.serialization import serialize_message
    return bytes(serialize_message(msg))


def _enum(cls, value):
    """``cls(value)`` for an rmw policy value (int or IntEnum); ``cls.UNKNOWN`` if foreign."""
    try:
        return cls(int(getattr(value, "value", value)))
    except (TypeError, ValueError):
        return cls.UNKNOWN


def _qos_time(d):
    """rmw time (sec, nsec) of an rclpy Duration, a nanosecond count or a (sec, nsec) pair.

    rclpy's ``Infinite`` is 2**63 - 1 ns, which gives rmw's RMW_DURATION_INFINITE
    (9223372036 s, 854775807 ns), the value rosbag2 writes for it.
    """
    if isinstance(d, QosTime):
        return d
    if isinstance(d, tuple) and len(d) == 2:
        return QosTime(int(d[0]), int(d[1]))
    sec, nsec = divmod(int(getattr(d, "nanoseconds", d)), 1_000_000_000)
    return QosTime(sec, nsec)


def bag_qos(profile):
    """The rosbags ``Qos`` of an rclpy ``QoSProfile`` (what a bag stores per publisher).

    Parameters
    ----------
    profile : rclpy.qos.QoSProfile or rosbags.interfaces.Qos
        Anything with the QoSProfile attributes: ``history``, ``depth``,
        ``reliability``, ``durability``, ``deadline``, ``lifespan``, ``liveliness``,
        ``liveliness_lease_duration``, ``avoid_ros_namespace_conventions``. The policy
        numbers are rmw's, which rclpy and rosbags share.

    Returns
    -------
    rosbags.interfaces.Qos
        Written to ``offered_qos_profiles`` as rosbag2 (Jazzy, metadata version 9)
        does: policy names in lower case, durations as ``{sec, nsec}``.

    Notes
    -----
    A publisher's profile as discovered (``get_publishers_info_by_topic``) has history
    ``unknown`` and depth 0: DDS discovery does not carry them. rosbag2 records exactly
    that, and its player then publishes with its default history.
    """
    if isinstance(profile, Qos):
        return profile
    return Qos(history=_enum(QosHistory, profile.history), depth=int(profile.depth),
               reliability=_enum(QosReliability, profile.reliability),
               durability=_enum(QosDurability, profile.durability),
               deadline=_qos_time(profile.deadline), lifespan=_qos_time(profile.lifespan),
               liveliness=_enum(QosLiveliness, profile.liveliness),
               liveliness_lease_duration=_qos_time(profile.liveliness_lease_duration),
               avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions))


class BagWriter:
    """Write a rosbag2 (MCAP or SQLite3) from raw CDR bytes or message objects.

    Parameters
    ----------
    path : str or Path
        Bag directory to create; must not exist.
    storage : {'mcap', 'sqlite3'}
    flush_period_s : float or None
        Flush to the OS at least this often [s, wall clock] while writing; None only
        flushes on :meth:`flush` / :meth:`close`.
    fsync : bool
        Also ``fsync`` on each flush (survives power loss, costs disk latency).
    compression : {'none', 'zstd', 'lz4'}
        MCAP: chunk compression (``zstd`` or ``lz4``). SQLite3: ``zstd`` is rosbag2's
        per-file compression at close; ``lz4`` is refused (see the module notes).
        Default ``'none'``, rosbag2's default; ``quad-record`` defaults to ``zstd``.

    Raises
    ------
    BagError
        Unknown storage or compression, or the bag cannot be created. Nothing is created
        when an option is refused.

    Examples
    --------
    >>> with BagWriter('/tmp/run1') as w:                     # doctest: +SKIP
    ...     w.add_topic('/quad/osem', 'sensor_msgs/msg/JointState')
    ...     w.write('/quad/osem', t_ns, cdr_bytes)
    """

    def __init__(self, path, storage="mcap", flush_period_s=1.0, fsync=False,
                 compression="none"):
        storage = str(storage).lower()
        plugins = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}
        if storage not in plugins:
            raise BagError(f"unknown storage {storage!r}; use 'mcap' or 'sqlite3'")
        if flush_period_s is not None and not flush_period_s > 0:
            raise BagError(f"flush_period_s must be > 0 or None, got {flush_period_s!r}")
        compression = check_compression(storage, compression)
        self.path = Path(path)
        self.storage = storage
        self.compression = compression
        self.flush_period_s = flush_period_s
        self.fsync = bool(fsync)
        try:
            self._w = Writer(self.path, version=9, storage_plugin=plugins[storage])
            if compression == "zstd":
                # MCAP: rosbags' "storage" mode = zstd chunks; SQLite3: rosbag2's file mode
                mode = CompressionMode.STORAGE if storage == "mcap" else CompressionMode.FILE
                self._w.set_compression(mode, CompressionFormat.ZSTD)
            self._w.open()
        except WriterError as exc:
            raise BagError(f"cannot create bag {self.path}: {exc}") from None
        except OSError as exc:
            raise BagError(f"cannot create bag {self.path}: {exc.strerror}") from None
        if compression == "lz4":
            # rosbags writes zstd chunks only; its MCAP writer takes any chunk compressor
            # (lz4 frames, as the MCAP spec and rosbag2's lz4 presets use), and its
            # reader (like the mcap library) decompresses lz4 chunks.
            st = self._w.storage
            if not (hasattr(st, "compressor") and hasattr(st, "compression")):
                self._w.abort()
                shutil.rmtree(self.path, ignore_errors=True)
                raise BagError("this rosbags version cannot write lz4 MCAP chunks; "
                               "use compression 'zstd' or 'none'")
            import lz4.frame
            st.compression, st.compressor = "lz4", lz4.frame.compress
        if storage == "sqlite3":
            conn = self._w.storage.conn
            conn.commit()
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute("PRAGMA synchronous=NORMAL")
        self._conns = {}
        self._last_flush = time.monotonic()
        self.n_written = 0
        self.closed = False

    # context manager -----------------------------------------------------------
    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close()

    @property
    def topics(self):
        """Topic -> message type of the topics added so far."""
        return {t: c.msgtype for t, c in self._conns.items()}

    def add_topic(self, topic, msgtype, qos_profiles=()):
        """Declare a topic before writing to it.

        Parameters
        ----------
        topic : str
            Absolute topic name (``/quad/osem``).
        msgtype : str
            ``pkg/msg/Type`` (``pkg/Type`` accepted).
        qos_profiles : sequence of rosbags ``Qos`` or rclpy ``QoSProfile``, optional
            The QoS offered by the topic's publishers (one per publisher), written to
            the topic's ``offered_qos_profiles`` in ``metadata.yaml`` and in the storage
            (MCAP channel metadata, SQLite3 ``topics`` table) as rosbag2 does, so that
            ``ros2 bag play`` republishes e.g. a transient-local topic as such.

        Returns
        -------
        str
            The topic, for use with :meth:`write`.
        """
        self._check_open()
        if not isinstance(topic, str) or not topic.startswith("/"):
            raise BagError(f"topic must be an absolute name starting with '/', got {topic!r}")
        if topic in self._conns:
            raise BagError(f"topic {topic!r} already added")
        msgtype = normalize_msgtype(msgtype)
        qos = [bag_qos(q) for q in qos_profiles]
        self._conns[topic] = self._w.add_connection(
            topic, msgtype, typestore=typestore(), offered_qos_profiles=qos)
        return topic

    def set_custom_data(self, key, value):
        """Store a string under ``custom_data`` in ``metadata.yaml`` (and the MCAP's
        rosbag2 metadata record). Must be called before :meth:`close`."""
        self._check_open()
        try:
            self._w.set_custom_data(str(key), value)
        except WriterError as exc:
            raise BagError(str(exc)) from None

    def write(self, topic, t_ns, data):
        """Append one serialized message.

        Parameters
        ----------
        topic : str
            A topic declared with :meth:`add_topic`.
        t_ns : int
            Log time [ns] (receive time for a recorder).
        data : bytes-like
            CDR serialization of a message of the topic's type.
        """
        conn = self._conns.get(topic)
        if conn is None:
            self._check_open()
            raise BagError(f"topic {topic!r} was not added; known: {sorted(self._conns)}")
        t_ns = int(t_ns)
        if t_ns < 0:
            raise BagError(f"negative log time {t_ns} ns")
        self._w.write(conn, t_ns, data)
        self.n_written += 1
        if self.flush_period_s is not None:
            now = time.monotonic()
            if now - self._last_flush >= self.flush_period_s:
                self.flush()

    def write_message(self, topic, t_ns, msg):
        """Serialize a message object (rclpy or rosbags) and append it."""
        conn = self._conns.get(topic)
        if conn is None:
            raise BagError(f"topic {topic!r} was not added; known: {sorted(self._conns)}")
        self.write(topic, t_ns, _serialize(msg, conn.msgtype))

    def flush(self):
        """Hand everything written so far to the OS (see the module notes)."""
        self._check_open()
        st = self._w.storage
        if self.storage == "mcap":
            if st.chunk.msgs:
                st.close_chunk()
            st.bio.flush()
            if self.fsync:
                os.fsync(st.bio.fileno())
        else:
            st.conn.commit()
            st.conn.execute("PRAGMA wal_checkpoint(PASSIVE)")
        self._last_flush = time.monotonic()

    def close(self):
        """Finish the bag (index, footer, ``metadata.yaml``). Idempotent."""
        if self.closed:
            return
        self.closed = True
        if self.storage == "sqlite3":
            # leave a self-contained .db3 (no -wal / -shm beside it), before a per-file
            # compression packs it
            conn = self._w.storage.conn
            conn.commit()
            conn.execute("PRAGMA journal_mode=DELETE")
        self._w.close()

    def _check_open(self):
        if self.closed:
            raise BagError(f"bag {self.path} is closed")


def check_compression(storage, compression):
    """The normalised ``compression`` for ``storage``; BagError names what is refused."""
    c = "none" if compression is None else str(compression).lower()
    if c not in COMPRESSIONS:
        raise BagError(f"unknown compression {compression!r}; use one of "
                       f"{', '.join(COMPRESSIONS)}")
    if storage == "sqlite3" and c == "lz4":
        raise BagError("compression 'lz4' is MCAP chunk compression; rosbag2's sqlite3 "
                       "storage compresses with zstd only (use 'zstd' or 'none')")
    return c


# -------------------------------------------------------------------------- reading

def _storage_file(path):
    """(storage kind, storage file) of a bag directory or a bare storage file."""
    p = Path(path)
    if p.is_file():
        if p.suffix == ".mcap":
            return "mcap", p
        if p.suffix == ".db3":
            return "sqlite3", p
        raise BagError(f"{p} is not a rosbag2: neither a bag directory nor a .mcap/.db3 file")
    if not p.is_dir():
        raise BagError(f"{p} does not exist")
    files = sorted(p.glob("*.mcap")) + sorted(p.glob("*.db3"))
    if not files:
        packed = sorted(p.glob("*.db3.zstd"))
        if packed:
            # per-file compressed at close, then killed before metadata.yaml was written
            return "sqlite3", packed[0]
        raise BagError(f"{p} is not a rosbag2: no metadata.yaml and no .mcap or .db3 file")
    # split bags need metadata.yaml; without it only the first file is read (the
    # reader says so)
    return ("mcap" if files[0].suffix == ".mcap" else "sqlite3"), files[0]


class BagReader:
    """Stream a rosbag2 (directory or bare ``.mcap`` / ``.db3``), also after a crash.

    Parameters
    ----------
    path : str or Path

    Attributes
    ----------
    path : Path
    storage : {'mcap', 'sqlite3'}
    mode : {'rosbags', 'stream'}
        ``'stream'`` when the bag had to be read with the non-seeking MCAP reader.
    problems : list of str
        Everything that was not as it should be (missing metadata, truncation, messages
        that did not decode); filled while reading too.
    truncated : bool
        True when the data ended in the middle of a record (a killed writer).
    offered_qos : dict
        Topic -> list of rosbags ``Qos`` offered by its publishers, as recorded.
    compression : str
        ``'none'``, the MCAP chunk compression (``'zstd'``, ``'lz4'``), or rosbag2's
        own compression as ``'zstd/file'`` / ``'zstd/message'``.

    Raises
    ------
    BagError
        Path missing, not a bag, or unreadable. The message says which.
    """

    def __init__(self, path):
        self.path = Path(path)
        self.problems = []
        self.truncated = False
        self._reader = None
        self._topics = None
        self._stream_qos = None
        self._stream_types = {}
        self._tmp = None
        self.mode = "rosbags"
        if not self.path.exists():
            raise BagError(f"{self.path} does not exist")
        has_meta = self.path.is_dir() and (self.path / "metadata.yaml").is_file()
        if has_meta:
            self.storage = None
            try:
                self._reader = Reader(self.path)
                self._reader.open()
                self.storage = self._storage_of_dir()
                return
            except (ReaderError, FileNotFoundError, KeyError, ValueError) as exc:
                self.problems.append(f"rosbags could not open the bag ({exc}); "
                                     "reading the storage file directly")
                self._reader = None
        elif self.path.is_dir():
            self.problems.append("metadata.yaml is missing (writer did not close: crash "
                                 "or kill?); reading the storage file directly")
        self.storage, self._file = _storage_file(self.path)
        if self.path.is_dir():
            n_files = len(list(self.path.glob("*.mcap")) + list(self.path.glob("*.db3")))
            if n_files > 1:
                self.problems.append(f"{n_files} storage files but no usable metadata.yaml: "
                                     f"reading only {self._file.name}")
        if self.storage == "sqlite3":
            if self._file.name.endswith(".zstd"):
                self._file = self._unpack(self._file)
            try:
                self._reader = Reader(self._file)
                self._reader.open()
            except (ReaderError, OSError) as exc:
                raise BagError(f"{self._file} is not a readable rosbag2 database: {exc}") from None
            return
        # MCAP: rosbags needs the footer; try it, else stream
        try:
            self._reader = Reader(self._file)
            self._reader.open()
        except (ReaderError, OSError) as exc:
            self._reader = None
            self._check_mcap_magic()
            self.mode = "stream"
            self.problems.append(f"MCAP file has no valid footer/summary ({exc}); reading "
                                 "it sequentially up to the last complete record")

    def _storage_of_dir(self):
        if list(self.path.glob("*.mcap")) or list(self.path.glob("*.mcap.zstd")):
            return "mcap"
        return "sqlite3"

    def _unpack(self, packed):
        """Decompress a per-file compressed ``.db3.zstd`` into a private temporary file."""
        import zstandard
        self.problems.append(f"{packed.name} is compressed and has no metadata.yaml (killed "
                             "while closing?); reading a decompressed copy")
        self._tmp = tempfile.TemporaryDirectory(prefix="quad-bag-")
        out = Path(self._tmp.name) / packed.name[:-len(".zstd")]
        try:
            with open(packed, "rb") as src, open(out, "wb") as dst:
                zstandard.ZstdDecompressor().copy_stream(src, dst)
        except (OSError, zstandard.ZstdError) as exc:
            raise BagError(f"{packed} does not decompress: {exc}") from None
        return out

    @property
    def offered_qos(self):
        """Topic -> list of rosbags ``Qos`` the topic's publishers offered (as recorded;
        empty when the writer stored none). Stream mode: from the MCAP channel records."""
        if self._reader is not None:
            out = {}
            for c in self._reader.connections:
                out.setdefault(c.topic, []).extend(getattr(c.ext, "offered_qos_profiles", []))
            return out
        if self._stream_qos is None:
            self.topics        # the scan fills it
        return {t: list(q) for t, q in (self._stream_qos or {}).items()}

    @property
    def compression(self):
        """How the data is compressed (see the class attributes)."""
        rd = self._reader
        mode = getattr(rd, "compression_mode", None) if rd is not None else None
        if mode:
            return f"{getattr(rd, 'compression_format', None) or 'zstd'}/{mode}"
        if self.storage != "mcap":
            return "none"
        if rd is not None:
            storages = self._mcap_storages() or []
            kinds = {c.compression for st in storages for c in st.chunks}
            if kinds:
                return ",".join(sorted(k or "none" for k in kinds))
        f = getattr(self, "_file", None)
        if f is None:
            f = next(iter(sorted(self.path.glob("*.mcap"))), None)
        return _mcap_chunk_compression(f)

    def _check_mcap_magic(self):
        with open(self._file, "rb") as f:
            head = f.read(8)
        if not head:
            raise BagError(f"{self._file} is empty (the writer died before writing anything)")
        if head != b"\x89MCAP0\r\n":
            raise BagError(f"{self._file} is not an MCAP file (bad magic)")

    # context manager -----------------------------------------------------------
    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close()

    def close(self):
        """Release the files."""
        if self._reader is not None:
            try:
                self._reader.close()
            except Exception:   # closing a half-open reader must not mask the real error
                pass
            self._reader = None
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None

    @property
    def topics(self):
        """Topic -> :class:`TopicInfo` (msgtype, message count or None when unknown).

        In stream mode this scans the file once (sequentially, bounded memory).
        """
        if self._topics is None:
            if self._reader is not None:
                counts = {}
                for c in self._reader.connections:
                    prev = counts.get(c.topic)
                    counts[c.topic] = TopicInfo(c.msgtype, (prev.count if prev else 0) + c.msgcount)
                self._topics = counts
            else:
                counts = {}
                self._stream_qos = {}
                self._stream_types = {}
                for topic, msgtype, _t, _d in self._stream_records(None, count_only=True):
                    info = counts.get(topic)
                    counts[topic] = TopicInfo(msgtype, (info.count if info else 0) + 1)
                # channels declared before the cut but without a message yet, as the
                # indexed path lists them (count 0)
                for topic, msgtype in self._stream_types.items():
                    counts.setdefault(topic, TopicInfo(msgtype, 0))
                self._topics = counts
        return dict(self._topics)

    @property
    def start_ns(self):
        """Log time of the first message [ns], None when unknown or empty."""
        if self._reader is not None and self._reader.message_count:
            return self._reader.start_time
        return None

    @property
    def end_ns(self):
        """Log time of the last message [ns], None when unknown or empty."""
        if self._reader is not None and self._reader.message_count:
            return self._reader.end_time - 1
        return None

    @property
    def message_count(self):
        """Number of messages (stream mode: counted by a scan)."""
        if self._reader is not None:
            return self._reader.message_count
        return sum(i.count for i in self.topics.values())

    def messages(self, topics=None, raw=False):
        """Yield ``(topic, t_ns, message)`` in log-time order.

        Parameters
        ----------
        topics : iterable of str, optional
            Only these topics (unknown names are ignored). None: all.
        raw : bool
            Yield CDR bytes instead of decoded ``rosbags`` dataclasses.

        Yields
        ------
        topic : str
        t_ns : int
            Log time [ns].
        message : rosbags dataclass or bytes
            Messages that fail to decode are skipped and listed in :attr:`problems`.
        """
        want = None if topics is None else set(topics)
        n_bad = 0
        # A bare .db3 (no metadata.yaml) of a per-message compressed bag: nothing says
        # so but the rows themselves; a CDR payload starts 00 00/00 01, never with
        # zstd's frame magic.
        bare_db = self.storage == "sqlite3" and getattr(self, "_file", None) is not None
        for topic, msgtype, t_ns, data in self._records(want):
            if bare_db and data[:4] == _ZSTD_MAGIC:
                import zstandard
                data = zstandard.ZstdDecompressor().decompress(data)
            if raw:
                yield topic, t_ns, data
                continue
            try:
                msg = decode_cdr(data, msgtype)
            except Exception as exc:   # corrupt data: skip, report, keep reading
                n_bad += 1
                if n_bad <= 10:
                    self.problems.append(f"{topic} at {t_ns} ns did not decode: {exc}")
                continue
            yield topic, t_ns, msg
        if n_bad > 10:
            self.problems.append(f"{n_bad} messages in all did not decode")

    def batches(self, topics=None, max_messages=65536):
        """Yield raw messages grouped by topic, a block at a time, in log-time order of blocks.

        Much faster than :meth:`messages` for high-rate topics: for an indexed MCAP each
        chunk is read once and its message index gives every record's offset, so no
        per-message parsing happens in Python. Other bags are grouped from
        :meth:`messages`. Within a block, messages of different topics are not
        interleaved; blocks follow each other in time.

        Parameters
        ----------
        topics : iterable of str, optional
        max_messages : int
            Block size of the generic path.

        Yields
        ------
        dict
            topic -> (log times [ns] as int64 array, messages): messages is a list of CDR
            bytes, or, when every message of the topic in the block has the same length
            L (the suite's JointState topics), a ``(k, L)`` uint8 array of them.
        """
        want = None if topics is None else set(topics)
        if self.storage == "sqlite3" and self._reader is not None:
            dbs = self._sqlite_files()
            if dbs is not None and len(dbs) == 1:
                yield from self._sqlite_batches(dbs[0], want)
                return
        storages = self._mcap_storages()
        if storages is not None:
            try:
                for st in storages:
                    yield from self._mcap_chunk_batches(st, want)
                return
            except _FallBack:
                pass      # nothing yielded yet (checked below); take the generic path
        block = {}
        n = 0
        for topic, t_ns, data in self.messages(topics=want, raw=True):
            logs, raws = block.setdefault(topic, ([], []))
            logs.append(t_ns)
            raws.append(data)
            n += 1
            if n >= max_messages:
                yield {t: (np.asarray(a, dtype=np.int64), b) for t, (a, b) in block.items()}
                block, n = {}, 0
        if block:
            yield {t: (np.asarray(a, dtype=np.int64), b) for t, (a, b) in block.items()}

    def _sqlite_files(self):
        """The database files holding plain CDR rows (per-file compressed bags: the
        reader's decompressed copies), or None when rows are compressed one by one."""
        if getattr(self, "_file", None) is not None:
            # a bare database says nothing about per-message compression but its rows
            con = sqlite3.connect(f"file:{self._file}?immutable=1", uri=True)
            try:
                row = con.execute("SELECT data FROM messages LIMIT 1").fetchone()
            except sqlite3.DatabaseError:
                row = None
            finally:
                con.close()
            if row is not None and bytes(row[0][:4]) == _ZSTD_MAGIC:
                return None
            return [self._file]
        mode = getattr(self._reader, "compression_mode", None)
        if mode == "message":
            return None
        if mode == "file":
            storages = getattr(self._reader.storage, "storages", None) or []
            paths = [getattr(st, "path", None) for st in storages]
            return None if None in paths or not paths else [Path(x) for x in paths]
        return sorted(self.path.glob("*.db3"))

    def _sqlite_batches(self, db, want, block_ns=5_000_000_000):
        """Blocks of ``block_ns`` log time: one indexed query each, grouped with numpy."""
        from operator import itemgetter
        con = sqlite3.connect(f"file:{db}?immutable=1", uri=True)
        try:
            names = dict(con.execute("SELECT id, name FROM topics").fetchall())
            ids = sorted(i for i, n in names.items() if want is None or n in want)
            if not ids:
                return
            lo, hi = con.execute("SELECT MIN(timestamp), MAX(timestamp) FROM messages").fetchone()
            if lo is None:
                return
            sel = ",".join(str(int(i)) for i in ids)
            all_ids = len(ids) == len(names)
            q = ("SELECT topic_id, timestamp, data FROM messages WHERE timestamp >= ? AND "
                 "timestamp < ?" + ("" if all_ids else f" AND topic_id IN ({sel})")
                 + " ORDER BY timestamp")
            get0, get1, get2 = itemgetter(0), itemgetter(1), itemgetter(2)
            t = lo
            while t <= hi:
                rows = con.execute(q, (t, t + block_ns)).fetchall()
                t += block_ns
                if not rows:
                    continue
                k = len(rows)
                tid = np.fromiter(map(get0, rows), dtype=np.int64, count=k)
                ts = np.fromiter(map(get1, rows), dtype=np.int64, count=k)
                data = list(map(get2, rows))
                out = {}
                for i in np.unique(tid):
                    idx = np.flatnonzero(tid == i)
                    raws = [data[idx[0]]] if idx.size == 1 else list(itemgetter(*idx.tolist())(data))
                    out[names[int(i)]] = (ts[idx], raws)
                yield out
        except sqlite3.DatabaseError as exc:
            self.truncated = True
            self.problems.append(f"reading the database stopped early: {exc}")
        finally:
            con.close()

    def _mcap_storages(self):
        """rosbags MCAP storage readers usable by the chunk path, or None."""
        if self._reader is None or self.storage != "mcap":
            return None
        if getattr(self._reader, "compression_mode", None):
            return None
        st = self._reader.storage
        storages = getattr(st, "storages", None)
        if storages is None:
            storages = [st]
        for s in storages:
            if not hasattr(s, "chunks") or not s.chunks or s.bio is None:
                return None
            if any(c.message_index_length == 0 for c in s.chunks):
                return None
        return storages

    def _mcap_chunk_batches(self, st, want):
        from rosbags.rosbag2.storage_mcap import decompress
        topic_of = {cid: ch.topic for cid, ch in st.channels.items()}
        ids = {cid for cid, tp in topic_of.items() if want is None or tp in want}
        bio = st.bio
        first = True
        for ch in sorted(st.chunks, key=lambda c: c.message_start_time):
            if not any(ch.channel_count.get(c, 0) for c in ids):
                continue
            try:
                bio.seek(ch.chunk_start_offset + 9 + 24)
                crc = struct.unpack("<I", bio.read(4))[0]
                bio.seek(ch.chunk_start_offset + 9 + 40 + len(ch.compression))
                comp = bio.read(ch.compressed_size)
                data = decompress(comp, ch.compression, ch.uncompressed_size, crc)
                bio.seek(ch.chunk_start_offset + ch.chunk_length)
                index = bio.read(ch.message_index_length)
            except (ReaderError, OSError, struct.error) as exc:
                if first:
                    raise _FallBack() from None
                self.truncated = True
                self.problems.append(f"reading stopped early in a chunk: {exc}")
                return
            first = False
            u8 = np.frombuffer(data, dtype=np.uint8)
            base = ch.chunk_start_offset + ch.chunk_length
            out = {}
            for cid in sorted(ids):
                off = ch.message_index_offsets.get(cid)
                if off is None:
                    continue
                p = off - base
                # MessageIndex: op(1) len(8) channel(2) records_len(4) (time u64, offset u64)*
                rl = struct.unpack_from("<I", index, p + 11)[0]
                pairs = np.frombuffer(index, dtype="<u8", count=rl // 8, offset=p + 15)
                pairs = pairs.reshape(-1, 2)
                logs = pairs[:, 0].astype(np.int64)
                offs = pairs[:, 1].astype(np.int64)
                # Message record: op(1) len(8) channel(2) seq(4) log(8) publish(8) data
                idx8 = offs[:, None] + 1 + np.arange(8)
                lens = u8[idx8].copy().view("<u8")[:, 0].astype(np.int64) - 22
                starts = offs + 31
                order = np.argsort(logs, kind="stable")
                logs, starts, lens = logs[order], starts[order], lens[order]
                if lens.size and (lens == lens[0]).all() and lens[0] > 0:
                    # uniform messages: one (k, L) uint8 matrix, gathered by numpy
                    rows = np.lib.stride_tricks.sliding_window_view(u8, int(lens[0]))
                    raws = rows[starts]
                else:
                    raws = [data[a:a + n] for a, n in zip(starts.tolist(), lens.tolist())]
                out[topic_of[cid]] = (logs, raws)
            if out:
                yield out

    def _records(self, want):
        if self._reader is None:
            yield from self._stream_records(want)
            return
        conns = [c for c in self._reader.connections if want is None or c.topic in want]
        if not conns:
            return
        try:
            for c, t_ns, data in self._reader.messages(connections=conns):
                yield c.topic, c.msgtype, t_ns, data
        except (ReaderError, OSError, ValueError) as exc:
            self.truncated = True
            self.problems.append(f"reading stopped early: {exc}")

    def _stream_records(self, want, count_only=False):
        """Sequential MCAP read with the ``mcap`` library, tolerant of a cut-off end."""
        from mcap.exceptions import McapError
        from mcap.records import Channel, Message, Schema
        from mcap.stream_reader import StreamReader
        channels = {}
        schemas = {}
        n = 0
        last_t = None
        with open(self._file, "rb") as f:
            reader = StreamReader(f, skip_magic=False)
            try:
                for rec in reader.records:
                    if isinstance(rec, Message):
                        ch = channels.get(rec.channel_id)
                        if ch is None:
                            continue
                        n += 1
                        last_t = rec.log_time
                        if want is None or ch[0] in want:
                            yield ch[0], ch[1], rec.log_time, (None if count_only else rec.data)
                    elif isinstance(rec, Schema):
                        schemas[rec.id] = rec.name
                    elif isinstance(rec, Channel):
                        channels[rec.id] = (rec.topic, schemas.get(rec.schema_id, ""))
                        if count_only and self._stream_qos is not None:
                            self._stream_qos.setdefault(rec.topic, []).extend(
                                _channel_qos(rec.metadata))
                            self._stream_types.setdefault(rec.topic, channels[rec.id][1])
            except (McapError, EOFError, OSError, ValueError, IndexError,
                    __import__("struct").error) as exc:
                if not count_only:
                    self.truncated = True
                    where = f"after {n} messages" + (
                        f", last log time {last_t} ns" if last_t is not None else "")
                    self.problems.append(
                        f"MCAP data ends inside a record {where} "
                        f"({type(exc).__name__}: {exc}); the rest is lost")


def _channel_qos(metadata):
    """The ``Qos`` list of an MCAP channel's ``offered_qos_profiles`` (``[]`` if unreadable)."""
    from rosbags.rosbag2.metadata import parse_qos
    try:
        return parse_qos(metadata.get("offered_qos_profiles", ""))
    except Exception:     # foreign or damaged metadata: the messages still read
        return []


def _mcap_chunk_compression(path):
    """Compression of the first chunk of an MCAP file ('none' if unchunked or unknown)."""
    from mcap.exceptions import McapError
    from mcap.records import Chunk
    from mcap.stream_reader import StreamReader
    if path is None:
        return "none"
    try:
        with open(path, "rb") as f:
            for rec in StreamReader(f, skip_magic=False, emit_chunks=True).records:
                if isinstance(rec, Chunk):
                    return rec.compression or "none"
    except (McapError, EOFError, OSError, ValueError, struct.error):
        pass
    return "none"


# -------------------------------------------------------------------------- repair

def repair_bag(path):
    """Make a bag left by a killed writer readable by any rosbag2 tool.

    MCAP: the readable messages are rewritten into a new, properly closed MCAP (with
    summary and footer) that replaces the old file. SQLite3: the database is opened
    read-write once so SQLite replays/discards its WAL, then checkpointed. In both
    cases ``metadata.yaml`` is regenerated.

    Parameters
    ----------
    path : str or Path
        Bag directory.

    Returns
    -------
    list of str
        What was found and done.

    Raises
    ------
    BagError
        Not a bag directory, or nothing readable.
    """
    path = Path(path)
    if not path.is_dir():
        raise BagError(f"{path} is not a bag directory")
    kind, storage_file = _storage_file(path)
    notes = []
    tmp = path.parent / f".{path.name}.repair"
    if tmp.exists():
        shutil.rmtree(tmp)
    if kind == "sqlite3":
        if storage_file.name.endswith(".zstd"):
            # packed at close, killed before metadata.yaml: unpack it, then as below
            import zstandard
            plain = storage_file.with_name(storage_file.name[:-len(".zstd")])
            with open(storage_file, "rb") as src, open(plain, "wb") as dst:
                zstandard.ZstdDecompressor().copy_stream(src, dst)
            storage_file.unlink()
            storage_file = plain
            notes.append(f"{plain.name}.zstd decompressed (the repaired bag is uncompressed)")
        with sqlite3.connect(storage_file) as c:
            c.execute("PRAGMA wal_checkpoint(TRUNCATE)")
            c.execute("PRAGMA journal_mode=DELETE")
        notes.append("database checkpointed")
        rd = Reader(storage_file)
        rd.open()
        try:
            conns = list(rd.connections)
            # rebuild metadata.yaml through the rosbags writer on an empty twin, then
            # fill in the real counts and times
            _write_metadata(path, "sqlite3", storage_file.name, rd, conns)
        finally:
            rd.close()
        notes.append("metadata.yaml regenerated")
        return notes
    src = BagReader(path)
    try:
        notes.extend(src.problems)
        topics = src.topics
        qos = src.offered_qos
        # keep what the recorder chose: its chunk compression and the offered QoS
        comp = src.compression
        comp = comp if comp in COMPRESSIONS else "zstd"
        with BagWriter(tmp, storage="mcap", flush_period_s=None, compression=comp) as w:
            for topic, info in topics.items():
                w.add_topic(topic, info.msgtype, qos.get(topic, ()))
            n = 0
            for topic, t_ns, data in src.messages(raw=True):
                w.write(topic, t_ns, data)
                n += 1
        notes.extend(p for p in src.problems if p not in notes)
    finally:
        src.close()
    new_file = tmp / f"{tmp.name}.mcap"
    dst = path / f"{path.name}.mcap"
    os.replace(new_file, dst)
    if storage_file != dst and storage_file.exists():
        storage_file.unlink()
    meta = (tmp / "metadata.yaml").read_text()
    meta = meta.replace(f"{tmp.name}.mcap", dst.name)
    (path / "metadata.yaml").write_text(meta)
    shutil.rmtree(tmp)
    notes.append(f"rewrote {n} messages into a closed MCAP; metadata.yaml regenerated")
    return notes


def _write_metadata(path, storage, filename, rd, conns):
    """metadata.yaml (version 9) for a storage file, from what a reader saw in it."""
    import yaml
    from rosbags.rosbag2.metadata import dump_qos_v9
    count = rd.message_count
    start = rd.start_time if count else 0
    duration = (rd.end_time - 1 - rd.start_time) if count else 0
    topics = [{
        "topic_metadata": {
            "name": c.topic, "type": c.msgtype, "serialization_format": "cdr",
            "offered_qos_profiles": dump_qos_v9(list(c.ext.offered_qos_profiles)),
            "type_description_hash": c.digest,
        },
        "message_count": c.msgcount,
    } for c in conns]
    meta = {"rosbag2_bagfile_information": {
        "version": 9, "storage_identifier": storage, "relative_file_paths": [filename],
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": count, "topics_with_message_count": topics,
        "compression_format": "", "compression_mode": "",
        "files": [{"path": filename, "starting_time": {"nanoseconds_since_epoch": start},
                   "duration": {"nanoseconds": duration}, "message_count": count}],
        "custom_data": None, "ros_distro": "rosbags",
    }}
    tmp = path / "metadata.yaml.tmp"
    tmp.write_text(yaml.safe_dump(meta, default_flow_style=False))
    os.replace(tmp, path / "metadata.yaml")
