"""Conversions between the suite's ROS messages and numpy arrays, by channel name.

Every conversion here works on message *objects* and needs no running ROS context:
rclpy message classes and the dataclasses that ``rosbags`` decodes are both accepted
(duck typing on the field names). They run once per sample at 512-2048 Hz, so the
name -> index permutation of a JointState is cached per name tuple.

Errors are :class:`MessageError` with a message that names the offending channel.
Non-finite values are not an error of the conversion; :func:`nonfinite_channels` says
which channels carry them so that a node can decide (and report) what to do.

Also here: stamps <-> float seconds / int nanoseconds, JSON in ``std_msgs/String``,
``diagnostic_msgs`` builders, and a vectorised decoder of many serialized JointState
messages at once (:class:`JointStateBatchDecoder`) for offline review of long bags.
"""

import json
import math
import struct

import numpy as np

__all__ = [
    "MessageError", "jointstate_to_array", "array_to_jointstate", "wrench_to_array",
    "array_to_wrench", "string_to_json", "json_to_string", "nonfinite_channels",
    "stamp_to_ns", "stamp_to_sec", "ns_to_stamp", "sec_to_stamp", "diagnostic_status",
    "diagnostic_array", "diagnostic_values", "JointStateBatchDecoder", "JointStateBatchEncoder",
    "WRENCH_FIELDS", "SampleWriter", "JointStateReader", "all_finite",
]

#: Order of the six numbers of a WrenchStamped as an array: force x, y, z [N], torque
#: about x, y, z [N m] -- i.e. the Euler basis L, T, V, R, P, Y.
WRENCH_FIELDS = ("force.x", "force.y", "force.z", "torque.x", "torque.y", "torque.z")

_JS_FIELDS = ("position", "velocity", "effort")


class MessageError(ValueError):
    """A message does not match what the suite's contract says it should contain."""


# ---------------------------------------------------------------------------- stamps

def stamp_to_ns(stamp):
    """Integer nanoseconds of a ``builtin_interfaces/Time`` (or anything with sec/nanosec).

    Parameters
    ----------
    stamp : object with ``sec`` and ``nanosec`` attributes

    Returns
    -------
    int
        ``sec * 1e9 + nanosec`` [ns].
    """
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def stamp_to_sec(stamp):
    """Float seconds of a ``builtin_interfaces/Time`` [s]."""
    return int(stamp.sec) + int(stamp.nanosec) * 1e-9


def ns_to_stamp(ns, stamp=None):
    """Fill (or create) a ``builtin_interfaces/Time`` from integer nanoseconds.

    Parameters
    ----------
    ns : int
        Time [ns], >= 0 (ROS time has a signed 32-bit second field; negative times are
        rejected because the suite never produces them).
    stamp : builtin_interfaces.msg.Time, optional
        Message to fill in place (avoids an allocation per sample).

    Returns
    -------
    builtin_interfaces.msg.Time
    """
    sec, nsec = _stamp_parts(ns)
    if stamp is None:
        from builtin_interfaces.msg import Time
        stamp = Time()
    stamp.sec = sec
    stamp.nanosec = nsec
    return stamp


def sec_to_stamp(t, stamp=None):
    """Fill (or create) a ``builtin_interfaces/Time`` from float seconds (rounded to 1 ns)."""
    if not math.isfinite(t):
        raise MessageError(f"time {t!r} s is not finite")
    return ns_to_stamp(round(t * 1e9), stamp)


# ------------------------------------------------------------------------ JointState

_perm_cache = {}


def _permutation(msg_names, names):
    """Index array p with ``values_in_msg[p] == values in `names` order`` (cached)."""
    key = (msg_names, names)
    p = _perm_cache.get(key)
    if p is not None:
        return p
    index = {}
    for i, n in enumerate(msg_names):
        if n in index:
            raise MessageError(f"duplicate channel name {n!r} in message names {list(msg_names)}")
        index[n] = i
    missing = [n for n in names if n not in index]
    if missing:
        raise MessageError(f"message lacks channel(s) {missing}; it has {list(msg_names)}, "
                           f"expected {list(names)}")
    unknown = [n for n in msg_names if n not in set(names)]
    if unknown:
        raise MessageError(f"message has unknown channel(s) {unknown}; expected {list(names)}")
    if len(set(names)) != len(names):
        raise MessageError(f"duplicate channel name in the expected names {list(names)}")
    p = np.array([index[n] for n in names], dtype=np.intp)
    if len(_perm_cache) > 256:   # bounded: the suite uses a handful of name sets
        _perm_cache.clear()
    _perm_cache[key] = p
    return p


def jointstate_to_array(msg, names, field="position"):
    """Values of a ``sensor_msgs/JointState`` field in the order of ``names``.

    Parameters
    ----------
    msg : sensor_msgs.msg.JointState or a rosbags-decoded JointState
    names : sequence of str
        Expected channel names, e.g. ``OSEM_NAMES``; the message may list them in any
        order but must contain exactly these names.
    field : {'position', 'velocity', 'effort'}

    Returns
    -------
    numpy.ndarray
        Shape ``(len(names),)``, float64, in ``names`` order. May contain non-finite
        values; see :func:`nonfinite_channels`.

    Raises
    ------
    MessageError
        Unknown field, missing / unknown / duplicate names, or a field whose length
        differs from the number of names.
    """
    if field not in _JS_FIELDS:
        raise MessageError(f"unknown JointState field {field!r}; use one of {_JS_FIELDS}")
    msg_names = tuple(msg.name)
    values = getattr(msg, field)
    if len(values) != len(msg_names):
        raise MessageError(
            f"JointState {field} has {len(values)} values for {len(msg_names)} names")
    p = _permutation(msg_names, tuple(names))
    return np.asarray(values, dtype=np.float64)[p]


def array_to_jointstate(values, names, field="position", stamp_ns=None, msg=None,
                        frame_id=""):
    """Build (or refill) a ``sensor_msgs/JointState`` from an array.

    Parameters
    ----------
    values : array_like, shape (len(names),)
    names : sequence of str
    field : {'position', 'velocity', 'effort'}
        The field that receives ``values``; the other two are left empty.
    stamp_ns : int, optional
        Header stamp [ns]; left unchanged (zero for a new message) if None.
    msg : sensor_msgs.msg.JointState, optional
        Message to refill in place (a node reuses one per publisher).
    frame_id : str

    Returns
    -------
    sensor_msgs.msg.JointState

    Raises
    ------
    MessageError
        Wrong shape, unknown field or duplicate names.
    """
    if field not in _JS_FIELDS:
        raise MessageError(f"unknown JointState field {field!r}; use one of {_JS_FIELDS}")
    v = np.asarray(values, dtype=np.float64)
    names = list(names)
    if v.shape != (len(names),):
        raise MessageError(f"{field} has shape {v.shape}, expected ({len(names)},) for {names}")
    if len(set(names)) != len(names):
        raise MessageError(f"duplicate channel name in {names}")
    if msg is None:
        from sensor_msgs.msg import JointState
        msg = JointState()
    msg.name = names
    for f in _JS_FIELDS:
        setattr(msg, f, v.tolist() if f == field else [])
    msg.header.frame_id = frame_id
    if stamp_ns is not None:
        ns_to_stamp(stamp_ns, msg.header.stamp)
    return msg


def all_finite(v):
    """True when every element of a 1-D float64 array is finite.

    One dot product decides the common case (a finite ``v . v`` has no NaN or Inf in
    it); only when it is not finite -- a bad value, or a huge one whose square
    overflows -- are the elements checked one by one. ~0.5 us against ~1.8 us for
    ``np.isfinite(v).all()`` on 6 values, measured here, and the same answer. A value
    above ~1e154 makes the square overflow, which numpy reports as a RuntimeWarning
    (once per process under Python's default warning filter); the answer is still right.

    Parameters
    ----------
    v : numpy.ndarray, shape (n,), float64
    """
    return math.isfinite(v.dot(v)) or bool(np.isfinite(v).all())


def nonfinite_channels(values, names):
    """Names of the channels whose value is NaN or infinite.

    Parameters
    ----------
    values : array_like, shape (n,)
    names : sequence of str, length n

    Returns
    -------
    list of str
        Empty when every value is finite.
    """
    v = np.asarray(values, dtype=np.float64)
    if v.shape != (len(names),):
        raise MessageError(f"values have shape {v.shape}, expected ({len(names)},)")
    bad = ~np.isfinite(v)
    if not bad.any():
        return []
    return [n for n, b in zip(names, bad) if b]


# ---------------------------------------------------------------------------- Wrench

def wrench_to_array(msg):
    """The six numbers of a ``geometry_msgs/WrenchStamped`` (or Wrench) as an array.

    Returns
    -------
    numpy.ndarray
        Shape (6,): force x, y, z [N], torque x, y, z [N m] (:data:`WRENCH_FIELDS`).
    """
    w = getattr(msg, "wrench", msg)
    f, t = w.force, w.torque
    return np.array([f.x, f.y, f.z, t.x, t.y, t.z], dtype=np.float64)


def array_to_wrench(values, stamp_ns=None, frame_id="", msg=None):
    """Build (or refill) a ``geometry_msgs/WrenchStamped`` from a (6,) array.

    Parameters
    ----------
    values : array_like, shape (6,)
        Force x, y, z [N], torque x, y, z [N m].
    stamp_ns : int, optional
        Header stamp [ns].
    frame_id : str
    msg : geometry_msgs.msg.WrenchStamped, optional
        Message to refill in place.
    """
    v = np.asarray(values, dtype=np.float64)
    if v.shape != (6,):
        raise MessageError(f"a wrench needs 6 values, got shape {v.shape}")
    if msg is None:
        from geometry_msgs.msg import WrenchStamped
        msg = WrenchStamped()
    f, t = msg.wrench.force, msg.wrench.torque
    f.x, f.y, f.z, t.x, t.y, t.z = (float(x) for x in v)
    msg.header.frame_id = frame_id
    if stamp_ns is not None:
        ns_to_stamp(stamp_ns, msg.header.stamp)
    return msg


# ------------------------------------------------------------------------ String JSON

def string_to_json(msg):
    """Parse the JSON object carried by a ``std_msgs/String``.

    Returns
    -------
    dict

    Raises
    ------
    MessageError
        Not JSON, or JSON that is not an object.
    """
    text = getattr(msg, "data", msg)
    try:
        obj = json.loads(text)
    except (TypeError, ValueError) as exc:
        raise MessageError(f"String does not hold JSON ({exc}): {str(text)[:80]!r}") from None
    if not isinstance(obj, dict):
        raise MessageError(f"String JSON is a {type(obj).__name__}, expected an object")
    return obj


def json_to_string(obj, msg=None):
    """Serialize a dict into a ``std_msgs/String`` (strict JSON: NaN/inf are refused).

    Raises
    ------
    MessageError
        ``obj`` is not a dict, holds a non-finite number or is not serializable.
    """
    if not isinstance(obj, dict):
        raise MessageError(f"expected a dict, got {type(obj).__name__}")
    try:
        text = json.dumps(obj, allow_nan=False, separators=(",", ":"))
    except (TypeError, ValueError) as exc:
        raise MessageError(f"cannot encode as strict JSON: {exc}") from None
    if msg is None:
        from std_msgs.msg import String
        msg = String()
    msg.data = text
    return msg


# ------------------------------------------------------------------------ diagnostics

_LEVELS = {"OK": 0, "WARN": 1, "ERROR": 2, "STALE": 3}


def diagnostic_status(name, values=None, level="OK", message="", hardware_id=""):
    """Build a ``diagnostic_msgs/DiagnosticStatus`` from a dict of values.

    Parameters
    ----------
    name : str
    values : dict, optional
        Key -> value; values are written as ``str(value)`` (floats with ``repr``
        precision so they read back exactly).
    level : {'OK', 'WARN', 'ERROR', 'STALE'} or int 0..3
    message : str
    hardware_id : str

    Returns
    -------
    diagnostic_msgs.msg.DiagnosticStatus
    """
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
    if isinstance(level, str):
        if level not in _LEVELS:
            raise MessageError(f"unknown diagnostic level {level!r}; use one of {list(_LEVELS)}")
        level = _LEVELS[level]
    if level not in (0, 1, 2, 3):
        raise MessageError(f"diagnostic level {level!r} outside 0..3")
    st = DiagnosticStatus()
    st.name = str(name)
    st.level = bytes([level])
    st.message = str(message)
    st.hardware_id = str(hardware_id)
    st.values = [KeyValue(key=str(k), value=repr(v) if isinstance(v, float) else str(v))
                 for k, v in (values or {}).items()]
    return st


def diagnostic_array(statuses, stamp_ns=None):
    """Wrap statuses in a ``diagnostic_msgs/DiagnosticArray`` with the given stamp [ns]."""
    from diagnostic_msgs.msg import DiagnosticArray
    arr = DiagnosticArray()
    arr.status = list(statuses)
    if stamp_ns is not None:
        ns_to_stamp(stamp_ns, arr.header.stamp)
    return arr


def diagnostic_values(status):
    """Key -> value strings of a DiagnosticStatus (rclpy or rosbags), and its level as int.

    Returns
    -------
    values : dict of str
    level : int
    """
    lvl = status.level
    if isinstance(lvl, (bytes, bytearray)):
        lvl = lvl[0] if lvl else 0
    return {kv.key: kv.value for kv in status.values}, int(lvl)


# ------------------------------------------------------- batch decoding of JointState

def _cdr_jointstate_layout(raw):
    """Walk one serialized JointState (CDR, little endian) and return its layout.

    Returns
    -------
    dict with ``names`` (tuple), ``frame_id``, ``fields`` {field: (offset, count)} of
    the float64 payloads (byte offsets into ``raw``), ``fixed`` (list of (start, stop)
    byte ranges that must be identical in every message of the same layout: lengths,
    counts and string contents -- not the stamp, the values or the alignment padding,
    which rclpy leaves uninitialised) and ``end``.
    """
    raw = bytes(raw)
    if len(raw) < 16 or raw[1] != 1:
        raise MessageError("not a little-endian CDR JointState")
    fixed = [(0, 2)]

    def align(p, n):
        # CDR alignment is relative to the end of the 4-byte encapsulation header.
        return 4 + (-(-(p - 4) // n)) * n

    def u32(p):
        if p + 4 > len(raw):
            raise MessageError("truncated JointState")
        return struct.unpack_from("<I", raw, p)[0]

    def string(p):
        n = u32(p)
        if p + 4 + n > len(raw):
            raise MessageError("truncated JointState")
        fixed.append((p, p + 4 + n))
        return raw[p + 4:p + 4 + max(n - 1, 0)].decode("utf-8", "replace"), p + 4 + n

    pos = 12                                    # header, stamp sec, nanosec
    frame_id, pos = string(pos)
    pos = align(pos, 4)
    count = u32(pos)
    fixed.append((pos, pos + 4))
    pos += 4
    names = []
    for _ in range(count):
        pos = align(pos, 4)
        name, pos = string(pos)
        names.append(name)
    fields = {}
    for f in _JS_FIELDS:
        pos = align(pos, 4)
        k = u32(pos)
        fixed.append((pos, pos + 4))
        pos += 4
        if k:
            pos = align(pos, 8)
        fields[f] = (pos, k)
        pos += 8 * k
        if pos > len(raw):
            raise MessageError("truncated JointState")
    return {"names": tuple(names), "frame_id": frame_id, "fields": fields,
            "fixed": fixed, "end": pos}


class JointStateBatchDecoder:
    """Decode many serialized JointState messages of one topic into arrays at once.

    A topic that always carries the same names in the same order has the same byte
    layout in every message; the decoder learns that layout from the first message and
    then reads stamps and values of a whole batch with numpy, after checking that every
    message has the learnt layout (same length and identical bytes outside the stamp and
    the float payloads). Messages that differ (other names, order or lengths) fall back
    to a per-message path that still maps values by name.

    Parameters
    ----------
    names : sequence of str
        Channel order of the output arrays.
    field : {'position', 'velocity', 'effort'}
    deserialize : callable(bytes) -> message
        Per-message fallback decoder (e.g. rosbags ``typestore.deserialize_cdr``).
    """

    def __init__(self, names, field, deserialize):
        if field not in _JS_FIELDS:
            raise MessageError(f"unknown JointState field {field!r}; use one of {_JS_FIELDS}")
        self.names = tuple(names)
        self.field = field
        self._deserialize = deserialize
        self._layout = None
        self.n_fallback = 0      # messages decoded one by one
        self.errors = []         # (index in batch, reason) of messages that failed

    def _learn(self, raw):
        lay = _cdr_jointstate_layout(raw)
        off, k = lay["fields"][self.field]
        if k != len(lay["names"]):
            return None
        try:
            p = _permutation(lay["names"], self.names)
        except MessageError:
            return None
        # Compare 32-bit words: every CDR field here is 4-byte aligned, so the words
        # holding fixed bytes are few; padding bytes inside them are masked out.
        L = len(raw)
        if L % 4:
            return None
        mask = np.zeros(L, dtype=np.uint8)
        for a, b in lay["fixed"]:
            mask[a:b] = 0xFF
        tmpl = np.frombuffer(bytes(raw), dtype=np.uint8) & mask
        m32 = mask.view("<u4")
        t32 = tmpl.view("<u4")
        words = np.flatnonzero(m32)
        return {"len": L, "off": off, "perm": p,
                "words": [(int(j), int(m32[j]), int(t32[j])) for j in words]}

    def decode(self, raws):
        """Decode a batch of serialized messages.

        Parameters
        ----------
        raws : list of bytes-like, or numpy.ndarray of uint8, shape (k, L)
            A 2-D array holds k messages of L bytes each (what
            :meth:`quad_msgs_tools.bag.BagReader.batches` yields for uniform messages).

        Returns
        -------
        stamps_ns : numpy.ndarray, int64, shape (k,)
        values : numpy.ndarray, float64, shape (k, len(names))
        ok : numpy.ndarray, bool, shape (k,)
            False for messages that could not be decoded (their row is NaN, stamp 0);
            the reasons are appended to :attr:`errors`.
        """
        k = len(raws)
        m = len(self.names)
        stamps = np.zeros(k, dtype=np.int64)
        values = np.full((k, m), np.nan)
        ok = np.zeros(k, dtype=bool)
        if k == 0:
            return stamps, values, ok
        matrix = isinstance(raws, np.ndarray)
        if matrix and (raws.ndim != 2 or raws.dtype != np.uint8):
            raise MessageError(f"a message matrix must be 2-D uint8, got {raws.dtype} {raws.shape}")
        if self._layout is None:
            try:
                self._layout = self._learn(bytes(raws[0]))
            except MessageError:
                self._layout = None
        lay = self._layout
        fast = np.zeros(k, dtype=bool)
        if lay is not None:
            L = lay["len"]
            if matrix:
                idx = np.arange(k) if raws.shape[1] == L else np.zeros(0, dtype=np.intp)
            else:
                lens = np.fromiter(map(len, raws), dtype=np.int64, count=k)
                idx = np.flatnonzero(lens == L)
            if idx.size:
                if matrix:
                    buf = np.ascontiguousarray(raws).data
                else:
                    buf = b"".join(raws) if idx.size == k else b"".join(raws[i] for i in idx)
                n = idx.size
                w = np.ndarray((n, L // 4), dtype="<u4", buffer=buf)
                good = np.ones(n, dtype=bool)
                for j, m32, t32 in lay["words"]:
                    col = w[:, j]
                    good &= (col == t32) if m32 == 0xFFFFFFFF else ((col & m32) == t32)
                # strided views into the joined buffer: no per-message Python work
                sec = np.ndarray((n,), dtype="<i4", buffer=buf, offset=4, strides=(L,))
                nsec = np.ndarray((n,), dtype="<u4", buffer=buf, offset=8, strides=(L,))
                vals = np.ndarray((n, m), dtype="<f8", buffer=buf, offset=lay["off"],
                                  strides=(L, 8))
                gi = idx[good]
                stamps[gi] = (sec[good].astype(np.int64) * 1_000_000_000
                              + nsec[good].astype(np.int64))
                values[gi] = vals[good][:, lay["perm"]]
                ok[gi] = True
                fast[gi] = True
        for i in np.flatnonzero(~fast):
            self.n_fallback += 1
            try:
                msg = self._deserialize(bytes(raws[i]))
                values[i] = jointstate_to_array(msg, self.names, self.field)
                stamps[i] = stamp_to_ns(msg.header.stamp)
                ok[i] = True
            except Exception as exc:  # a corrupt message must not stop a review
                if len(self.errors) < 100:
                    self.errors.append((int(i), f"{type(exc).__name__}: {exc}"))
        return stamps, values, ok


class JointStateBatchEncoder:
    """Serialize many JointState messages of one layout at once (the decoder's inverse).

    One template message is serialized with rclpy; stamps and values of a batch are then
    written into copies of it with numpy. Used to synthesise long bags quickly.

    Parameters
    ----------
    names : sequence of str
    field : {'position', 'velocity', 'effort'}
    frame_id : str
    """

    def __init__(self, names, field="position", frame_id=""):
        from rclpy.serialization import serialize_message
        m = array_to_jointstate(np.zeros(len(names)), names, field=field, frame_id=frame_id)
        raw = bytes(serialize_message(m))
        lay = _cdr_jointstate_layout(raw)
        self._tmpl = np.frombuffer(raw, dtype=np.uint8).copy()
        # rclpy leaves padding uninitialised; zero it so output is deterministic
        keep = np.zeros(raw.__len__(), dtype=bool)
        for a, b in lay["fixed"]:
            keep[a:b] = True
        keep[4:12] = True
        self._tmpl[~keep] = 0
        # cut rclpy's trailing buffer padding: the result is the exact CDR length, as
        # messages arrive over DDS (and as rosbags' deserializer requires)
        self._tmpl = self._tmpl[:lay["end"]]
        self.L = lay["end"]
        self.m = len(names)
        self.off = lay["fields"][field][0]

    def encode(self, stamps_ns, values):
        """Serialized messages for stamps [ns] (k,) and values (k, len(names)).

        Returns
        -------
        list of bytes
        """
        stamps_ns = np.asarray(stamps_ns, dtype=np.int64)
        values = np.asarray(values, dtype=np.float64)
        k = stamps_ns.size
        if values.shape != (k, self.m):
            raise MessageError(f"values have shape {values.shape}, expected ({k}, {self.m})")
        if k and stamps_ns.min() < 0:
            raise MessageError("negative stamp")
        buf = np.tile(self._tmpl, (k, 1))
        sec, nsec = np.divmod(stamps_ns, 1_000_000_000)
        buf[:, 4:8] = sec.astype("<i4").view(np.uint8).reshape(k, 4)
        buf[:, 8:12] = nsec.astype("<u4").view(np.uint8).reshape(k, 4)
        buf[:, self.off:self.off + 8 * self.m] = (
            values.astype("<f8").view(np.uint8).reshape(k, 8 * self.m))
        data = buf.tobytes()
        L = self.L
        return [data[i * L:(i + 1) * L] for i in range(k)]


# ------------------------------------------------- per-sample serialized fast path

_MAX_STAMP_NS = 2**31 * 1_000_000_000     # first time whose seconds overflow int32


def _stamp_parts(stamp_ns):
    """(sec, nanosec) of a stamp [ns]; negative times and 32-bit second overflow raise MessageError."""
    ns = int(stamp_ns)
    if ns < 0:
        raise MessageError(f"negative time {ns} ns cannot be a ROS stamp")
    sec, nsec = divmod(ns, 1_000_000_000)
    if sec >= 2**31:
        raise MessageError(f"time {ns} ns overflows the 32-bit seconds of a ROS stamp")
    return sec, nsec


class SampleWriter:
    """Serialized messages of one fixed layout, one per sample: stamp and values patched.

    The per-sample topics always carry the same names (JointState) or the same fields
    (WrenchStamped, Clock), so their CDR bytes differ only in the stamp and the float64
    payload. rclpy's ``publish(msg)`` converts the whole message, names included, on
    every call (27 us for a 6-channel JointState, 39 us for the 24-channel truth, measured
    here); ``publish(bytes)`` of a refilled template costs 11-13 us. Subscribers cannot
    tell the difference: the bytes are what rclpy would have serialized (padding zeroed).

    Build one with :meth:`jointstate`, :meth:`wrench` or :meth:`clock`.
    """

    def __init__(self, template, stamp_offset, value_offset, n_values):
        self._buf = bytearray(template)
        self._stamp_offset = int(stamp_offset)
        self.n = int(n_values)
        self._values = (np.frombuffer(self._buf, dtype="<f8", count=self.n,
                                      offset=int(value_offset)) if self.n else None)

    @classmethod
    def jointstate(cls, names, field="position", frame_id=""):
        """Writer of JointState messages carrying ``names`` with values in ``field``."""
        enc = JointStateBatchEncoder(names, field=field, frame_id=frame_id)
        return cls(enc._tmpl.tobytes(), 4, enc.off, len(tuple(names)))

    @classmethod
    def wrench(cls, frame_id=""):
        """Writer of WrenchStamped messages (values in :data:`WRENCH_FIELDS` order)."""
        from geometry_msgs.msg import WrenchStamped
        sentinel = [(i + 1) * 1.0e-301 for i in range(6)]
        raw = _serialized(array_to_wrench(sentinel, frame_id=frame_id, msg=WrenchStamped()))
        off = _find_doubles(raw, sentinel)
        # zero rclpy's uninitialised padding between frame_id and the doubles
        end_frame = 16 + len(frame_id.encode()) + 1
        raw = raw[:end_frame] + bytes(off - end_frame) + raw[off:off + 48]
        return cls(raw, 4, off, 6)

    @classmethod
    def clock(cls):
        """Writer of rosgraph_msgs/Clock messages (no values: the stamp is the message)."""
        from rosgraph_msgs.msg import Clock
        raw = _serialized(Clock())
        return cls(raw[:12], 4, 0, 0)

    def encode(self, stamp_ns, values=None):
        """The serialized message for one sample.

        Parameters
        ----------
        stamp_ns : int
            Header stamp [ns], >= 0.
        values : array_like of shape (n,), optional
            Payload in the writer's channel order (none for a Clock).

        Returns
        -------
        bytes
            Ready for ``Publisher.publish``.
        """
        if type(stamp_ns) is int and 0 <= stamp_ns < _MAX_STAMP_NS:
            sec, nsec = divmod(stamp_ns, 1_000_000_000)
        else:
            sec, nsec = _stamp_parts(stamp_ns)
        struct.pack_into("<iI", self._buf, self._stamp_offset, sec, nsec)
        if self.n:
            v = np.asarray(values, dtype=np.float64)
            if v.shape != (self.n,):
                raise MessageError(f"values have shape {v.shape}, expected ({self.n},)")
            self._values[:] = v
        return bytes(self._buf)


def _serialized(msg):
    from rclpy.serialization import serialize_message
    return bytes(serialize_message(msg))


def _find_doubles(raw, values):
    """Byte offset of the float64 run ``values`` in ``raw`` (one exact match required)."""
    pattern = struct.pack(f"<{len(values)}d", *values)
    off = raw.find(pattern)
    if off < 0 or raw.find(pattern, off + 1) >= 0:
        raise MessageError("cannot locate the payload in the serialized template")
    return off


class JointStateReader:
    """Stamp and values of one serialized JointState (a ``raw=True`` subscription's bytes).

    A message with the expected layout (names in the expected order, only ``field``
    filled) is read at fixed offsets after comparing its fixed bytes (lengths, counts,
    names) with a template; anything else -- names in another order, wrong lengths,
    other fields filled -- is deserialized with rclpy and converted by name with
    :func:`jointstate_to_array`, so the result (values or error) is the same as for the
    message object. Values are bit-identical either way.

    Parameters
    ----------
    names : sequence of str
    field : {'position', 'velocity', 'effort'}
    frame_id : str
        The ``header.frame_id`` the writer is expected to send (part of the fast path's
        template; another frame takes the slower path, with the same result).
    """

    def __init__(self, names, field="position", frame_id=""):
        self.names = tuple(names)
        self.field = field
        enc = JointStateBatchEncoder(self.names, field=field, frame_id=frame_id)
        tmpl = enc._tmpl.tobytes()
        lay = _cdr_jointstate_layout(tmpl)
        self._len = len(tmpl)
        self._off = enc.off
        self._n = len(self.names)
        # fixed byte ranges after the stamp, merged where they touch
        segs = []
        for a, b in sorted(r for r in lay["fixed"] if r[0] >= 12):
            if segs and a <= segs[-1][1]:
                segs[-1][1] = max(segs[-1][1], b)
            else:
                segs.append([a, b])
        self._segments = [(a, b, tmpl[a:b]) for a, b in segs]
        self._head = tmpl[0:2]
        # The suite's writers send the template's bytes exactly (padding zeroed): for
        # them two comparisons replace the segment walk.
        self._v_end = self._off + 8 * self._n
        self._pre = tmpl[:4]
        self._mid = tmpl[12:self._off]
        self._tail = tmpl[self._v_end:]
        self.n_fallback = 0      # messages that took the per-message rclpy path

    def decode(self, raw):
        """Decode one message.

        Returns
        -------
        stamp_ns : int or None
            None when the bytes are not a JointState at all.
        values : numpy.ndarray of shape (n,) or None
            In ``names`` order; None when the channels do not match (see ``problem``).
        problem : str or None
            Why ``values`` (or the stamp) is None, as :class:`MessageError` words it.
        """
        # rclpy's own serialize_message pads the buffer; DDS delivers the exact length
        if (len(raw) == self._len and raw[12:self._off] == self._mid
                and raw[self._v_end:] == self._tail and raw[:4] == self._pre) or (
                0 <= len(raw) - self._len <= 8 and raw[0:2] == self._head and all(
                    raw[a:b] == s for a, b, s in self._segments)):
            sec, nsec = struct.unpack_from("<iI", raw, 4)
            values = np.frombuffer(raw, dtype="<f8", count=self._n, offset=self._off).copy()
            return sec * 1_000_000_000 + nsec, values, None
        self.n_fallback += 1
        try:
            from rclpy.serialization import deserialize_message
            from sensor_msgs.msg import JointState
            msg = deserialize_message(raw, JointState)
        except Exception as exc:  # noqa: BLE001 -- not a JointState: say so, no crash
            return None, None, f"not a serialized JointState ({type(exc).__name__}: {exc})"
        stamp = stamp_to_ns(msg.header.stamp)
        try:
            return stamp, jointstate_to_array(msg, self.names, self.field), None
        except MessageError as exc:
            return stamp, None, str(exc)
