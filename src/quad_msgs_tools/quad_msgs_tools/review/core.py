"""The review itself: one streaming pass over a bag, bounded memory, numbers out.

:class:`Reviewer` is fed ``(topic, t_ns, raw CDR)`` in log-time order and keeps only
accumulators: running moments per state, streaming Welch spectra, a min/max envelope of
the run, the response windows after kicks and trips (at most ``settling.max_window_s``
each, freed once measured), a latency histogram and the sparse topics' content (events,
states, parameter changes, diagnostics summaries). High-rate JointState topics are
buffered and decoded in batches with :class:`~quad_msgs_tools.messages.JointStateBatchDecoder`;
sparse topics are decoded one by one.

Time base: everything is reported in seconds on the ``osem`` stamp clock (see
docs/architecture.md). Messages without a stamp (String topics) are placed with their
log time minus the latest ``log - stamp`` offset seen on ``osem`` (or ``truth``).
"""

import bisect
import itertools
import json
import math
from collections import defaultdict

import numpy as np

from ..bag import BagError, BagReader, decode_cdr
from ..conventions import DEFAULT_NAMESPACE, OSEM_NAMES, TOPICS
from ..messages import JointStateBatchDecoder, diagnostic_values
from .config import load_review_config
from .budget import compare as budget_compare, ratio_summary
from .noise import NoiseSpectra, regime_label
from .signal_tools import (Envelope, LogHistogram, RunningStats, StreamingWelch,
                           envelope_settling_time, pow2_segment, settling_times)

__all__ = ["Reviewer", "review_bag", "detect_namespace", "ROLES"]

#: role -> (topic key in conventions.TOPICS, expected message type)
ROLES = {
    "osem": ("osem", "sensor_msgs/msg/JointState"),
    "drive": ("drive", "sensor_msgs/msg/JointState"),
    "truth": ("truth", "sensor_msgs/msg/JointState"),
    "wrench": ("wrench", "geometry_msgs/msg/WrenchStamped"),
    "state": ("supervisor_state", "std_msgs/msg/String"),
    "metrics": ("metrics", "std_msgs/msg/String"),
    "events": ("events", "std_msgs/msg/String"),
    "diagnostics": ("diagnostics", "diagnostic_msgs/msg/DiagnosticArray"),
    "parameter_events": (None, "rcl_interfaces/msg/ParameterEvent"),
}
_BATCH_ROLES = ("osem", "truth", "drive")
_READ_ROLES = ("osem", "truth", "drive", "state", "metrics", "events", "diagnostics",
               "parameter_events")
_DISTURBANCES = ("kick", "trip")
_MAX_EVENTS = 10000


def detect_namespace(topics):
    """Guess the suspension namespace from the topic names (``/quad/osem`` -> ``/quad``).

    Returns
    -------
    str or None
    """
    cands = defaultdict(int)
    for t in topics:
        for key in ("osem", "truth", "events", "drive", "supervisor_state"):
            suffix = "/" + TOPICS[key]
            if t.endswith(suffix):
                cands[t[: -len(suffix)] or "/"] += 1
    if not cands:
        return None
    return max(sorted(cands), key=lambda k: cands[k])


def _topic_for(role, ns):
    key, _ = ROLES[role]
    if key is None:
        return "/parameter_events"
    rel = TOPICS[key]
    if rel.startswith("/"):
        return rel
    return (ns.rstrip("/") + "/" + rel) if ns != "/" else "/" + rel


def _param_value(v):
    """Python value of an rcl_interfaces/ParameterValue."""
    kind = int(v.type)
    fields = {1: "bool_value", 2: "integer_value", 3: "double_value", 4: "string_value",
              5: "byte_array_value", 6: "bool_array_value", 7: "integer_array_value",
              8: "double_array_value", 9: "string_array_value"}
    f = fields.get(kind)
    if f is None:
        return None
    val = getattr(v, f)
    if isinstance(val, np.ndarray):
        return val.tolist()
    if isinstance(val, (list, tuple)) or hasattr(val, "tolist"):
        return list(val.tolist() if hasattr(val, "tolist") else val)
    return val


#: How many of the most recently answered osem stamps the review remembers to tell a
#: repeated drive from an answer (as its osem index: ~2 min at 512 Hz).
ANSWERED_WINDOW = 65536

class _Window:
    """Full-rate test-mass response around one disturbance."""

    def __init__(self, event, t0, pre_s, max_s):
        self.event = event
        self.t0 = t0
        self.t_start = t0 - pre_s
        self.t_end = t0 + max_s
        self.t = []
        self.x = []

    def add(self, t, x):
        sel = (t >= self.t_start) & (t <= self.t_end)
        if sel.any():
            self.t.append(t[sel])
            self.x.append(x[sel])

    def arrays(self, m):
        if not self.t:
            return np.zeros(0), np.zeros((0, m))
        t = np.concatenate(self.t)
        x = np.concatenate(self.x)
        order = np.argsort(t, kind="stable")
        return t[order], x[order]


class Reviewer:
    """Streaming review of the suite's topics (pure: no rclpy).

    Parameters
    ----------
    topics : dict
        Topic -> :class:`~quad_msgs_tools.bag.TopicInfo` of the bag.
    config : dict, optional
        The ``review`` settings (:func:`load_review_config` if omitted).
    namespace : str, optional
        Suspension namespace; detected from the topic names if omitted.
    batch : int
        Buffered high-rate messages before a decode pass.
    budgets : callable, optional
        Budget provider ``(law, gain_state, fs) -> quad-budget/1 dict or None``
        (:mod:`quad_msgs_tools.review.budget`); with one, the results hold
        ``budget_comparison``.

    Use :meth:`feed` for every message, then :meth:`finish` for the results.
    """

    def __init__(self, topics, config=None, namespace=None, batch=16384, budgets=None):
        self.cfg = config if config is not None else load_review_config()
        self.noise = NoiseSpectra(self.cfg["noise_spectrum"])
        self.budget_provider = budgets
        self.noise_states, self.noise_regimes, self.budget_cmp = {}, {}, []
        self.budget_docs = {}
        self.problems = []
        self.bag_topics = dict(topics)
        ns = namespace or detect_namespace(self.bag_topics)
        if ns is None:
            ns = DEFAULT_NAMESPACE
            self.problems.append(
                f"no suite topics found (looked for */osem, */truth, */events ...); "
                f"assuming namespace {ns}")
        self.namespace = ns
        self.role_of = {}
        self.topic_of = {}
        for role in ROLES:
            t = _topic_for(role, ns)
            self.topic_of[role] = t
            info = self.bag_topics.get(t)
            if info is None:
                continue
            if info.msgtype != ROLES[role][1]:
                self.problems.append(f"{t} has type {info.msgtype}, expected "
                                     f"{ROLES[role][1]}; ignored")
                continue
            self.role_of[t] = role
        missing = [self.topic_of[r] for r in ("osem", "drive", "truth", "events", "state",
                                              "diagnostics")
                   if self.topic_of[r] not in self.role_of]
        if missing:
            self.problems.append("missing topics: " + ", ".join(missing))
        self.read_topics = [t for t, r in self.role_of.items() if r in _READ_ROLES]
        self.batch = int(batch)

        self._pending = {r: [] for r in _BATCH_ROLES}     # [(log_ns array, raws)]
        self._sparse = []                                 # (log_ns, role, raw)
        self._n_pending = 0
        self._decoders = {}
        self.names = {"osem": list(OSEM_NAMES), "drive": list(OSEM_NAMES), "truth": None}
        self.n_msgs = defaultdict(int)
        self.first_log = None
        self.last_log = None
        self.offset_ns = None        # log time - stamp time
        self.fs = None
        self.fs_of = {}              # role -> sample rate [Hz] from the stamps
        self._tm_names = None
        self.t_first_stamp = None
        self.t_last_stamp = None

        self.events = []
        self.n_events_dropped = 0
        self.states = []             # (t, state, source)
        self._have_state_events = False
        self.n_state_msgs = 0
        self._state_t = np.zeros(0)
        self._state_names = []
        self.param_changes = []
        self.n_param_new = 0
        self.n_param_unchanged = 0
        self._param_last = {}
        self.diag = {}
        self.last_metrics = None

        self.stats = {}              # (signal, state) -> RunningStats
        self.welch = {}              # (signal, state) -> StreamingWelch
        self._welch_last = {}        # (signal, state) -> last stamp fed [s]
        self.envelopes = {}          # signal -> Envelope
        self.windows_open = []
        self.windows_done = []       # settling results + decimated traces
        self._truth_ring = (np.zeros(0), None)
        self._osem_recent = (np.zeros(0, np.int64), np.zeros(0, np.int64))
        lat = self.cfg["latency"]
        self.latency = LogHistogram(lat["histogram_range_s"][0], lat["histogram_range_s"][1],
                                    int(lat["histogram_bins"]))
        self.n_drive_matched = 0
        self.n_drive_unmatched = 0
        self.n_drive_repeated = 0
        self._answered = np.zeros(0, np.int64)   # osem stamps a drive has answered [ns]
        self.n_nonfinite = defaultdict(int)

    # ------------------------------------------------------------------ input
    def feed(self, topic, t_ns, raw):
        """Take one message of the bag (log time ``t_ns`` [ns], CDR bytes)."""
        self.feed_batch(topic, np.array([t_ns], dtype=np.int64), [raw])
        self.maybe_flush()

    def maybe_flush(self):
        """Decode and process the buffered messages once enough have accumulated.

        Called after each complete block of messages (so that a ``drive`` is never
        processed before the ``osem`` sample it answers when both are in the block).
        """
        if self._n_pending >= self.batch or len(self._sparse) >= 4096:
            self._flush()

    def feed_batch(self, topic, logs, raws):
        """Take several messages of one topic (log times [ns] int64 (k,), CDR bytes list)."""
        role = self.role_of.get(topic)
        if role is None or len(raws) == 0:
            return
        k = len(raws)
        self.n_msgs[role] += k
        lo, hi = int(logs.min()), int(logs.max())
        self.first_log = lo if self.first_log is None else min(self.first_log, lo)
        self.last_log = hi if self.last_log is None else max(self.last_log, hi)
        if role in _BATCH_ROLES:
            self._pending[role].append((logs, raws))
            self._n_pending += k
        else:
            self._sparse.extend(zip(logs.tolist(), [role] * k, raws))

    # ---------------------------------------------------------------- batches
    def _decoder(self, role, raw):
        dec = self._decoders.get(role)
        if dec is None:
            msgtype = ROLES[role][1]
            field = "effort" if role == "drive" else "position"
            if role == "truth":
                try:
                    self.names["truth"] = list(decode_cdr(raw, msgtype).name)
                except BagError as exc:
                    self.problems.append(f"first truth message does not decode: {exc}")
                    return None
            else:
                self.names[role] = self._channel_names(role, raw, msgtype)
            dec = JointStateBatchDecoder(self.names[role], field,
                                         lambda b, mt=msgtype: decode_cdr(b, mt))
            self._decoders[role] = dec
        return dec

    def _channel_names(self, role, raw, msgtype):
        """The OSEM channel names of ``osem`` or ``drive``: the first message's (the
        suspension's own layout names; the quad's F1..SD in their order), the other
        stream's order when it has the same set, ``OSEM_NAMES`` when it does not decode."""
        try:
            names = list(decode_cdr(raw, msgtype).name)
        except BagError:
            return list(OSEM_NAMES)      # its messages are then counted undecodable
        peer = "drive" if role == "osem" else "osem"
        other = self.names[peer] if peer in self._decoders else None
        if other is not None and set(names) != set(other):
            self.problems.append(f"{role} channels {names} are not {peer}'s {other}")
        if set(names) == set(OSEM_NAMES):
            return list(OSEM_NAMES)
        return list(other) if other is not None and set(names) == set(other) else names

    def _decode(self, role):
        items = self._pending[role]
        self._pending[role] = []
        if not items:
            return None
        dec = self._decoder(role, bytes(items[0][1][0]))
        if dec is None:
            return None
        logs = np.concatenate([a for a, _ in items])
        blocks = [b for _, b in items]
        if len(blocks) == 1:
            raws = blocks[0]
        elif all(isinstance(b, np.ndarray) for b in blocks) and len({b.shape[1] for b in blocks}) == 1:
            raws = np.concatenate(blocks)
        elif not any(isinstance(b, np.ndarray) for b in blocks):
            raws = list(itertools.chain.from_iterable(blocks))
        else:
            raws = [bytes(r) if isinstance(r, np.ndarray) else r for b in blocks for r in b]
        stamps, vals, ok = dec.decode(raws)
        if not ok.all():
            self.n_nonfinite[role + "_undecodable"] += int((~ok).sum())
        return logs[ok], stamps[ok], vals[ok]

    def _flush(self):
        decoded = {r: self._decode(r) for r in _BATCH_ROLES}
        self._n_pending = 0
        # clock offset and rate first, so sparse messages can be placed in stamp time
        for r in _BATCH_ROLES:
            d = decoded[r]
            if d is not None and d[1].size > 8 and r not in self.fs_of:
                # each stream its own rate: truth may be decimated (sim truth_decimation)
                dt = np.diff(d[1]) * 1e-9
                dt = dt[dt > 0]
                if dt.size:
                    self.fs_of[r] = 1.0 / float(np.median(dt))
        self.fs = self.fs_of.get("osem", self.fs_of.get("truth", self.fs_of.get("drive")))
        for r in ("osem", "truth"):
            d = decoded[r]
            if d is not None and d[0].size:
                self.offset_ns = int(np.median(d[0] - d[1]))
                break
        sparse, self._sparse = self._sparse, []
        sparse.sort(key=lambda m: m[0])
        for log_ns, role, raw in sparse:
            self._sparse_one(log_ns, role, raw)
        for r in _BATCH_ROLES:
            if decoded[r] is not None and decoded[r][0].size:
                self._samples(r, *decoded[r])

    def _t_of_log(self, log_ns):
        off = self.offset_ns if self.offset_ns is not None else 0
        return (log_ns - off) * 1e-9

    # ----------------------------------------------------------- sparse topics
    def _sparse_one(self, log_ns, role, raw):
        if isinstance(raw, np.ndarray):
            raw = raw.tobytes()
        try:
            msg = decode_cdr(raw, ROLES[role][1])
        except BagError as exc:
            self.problems.append(f"{self.topic_of[role]} message at {log_ns} ns: {exc}")
            return
        t_log = self._t_of_log(log_ns)
        if role == "events":
            try:
                ev = json.loads(msg.data)
                if not isinstance(ev, dict):
                    raise ValueError("not a JSON object")
            except ValueError as exc:
                self.problems.append(f"event at t={t_log:.3f} s is not JSON ({exc}): "
                                     f"{msg.data[:60]!r}")
                return
            self._event(ev, t_log)
        elif role == "state":
            self.n_state_msgs += 1
            # the events topic is authoritative (exact sample times); the state topic is
            # transient-local, so a late recorder receives old states at its join time
            if not self._have_state_events:
                self._state_change(t_log, str(msg.data).strip(), "supervisor/state")
        elif role == "parameter_events":
            node = str(msg.node)
            # the event's own stamp is the changing node's clock at the change (sim time
            # in lockstep), exact where the log time carries the recorder's latency
            t_set = msg.stamp.sec + msg.stamp.nanosec * 1e-9
            t_param = t_set if t_set > 0 else t_log
            self.n_param_new += len(msg.new_parameters)
            for p in msg.new_parameters:
                self._param_last[(node, str(p.name))] = _param_value(p.value)
                if str(p.name) == "control_law":       # the law before any switch
                    self.noise.initial(law=_param_value(p.value))
                elif str(p.name) == "gain_state":
                    self.noise.initial(gain_state=_param_value(p.value))
            for p in msg.changed_parameters:
                key, val = (node, str(p.name)), _param_value(p.value)
                if key in self._param_last and self._param_last[key] == val:
                    self.n_param_unchanged += 1      # set to the value it had: not a change
                    continue
                self._param_last[key] = val
                if len(self.param_changes) < _MAX_EVENTS:
                    self.param_changes.append({"t": t_param, "node": node, "name": key[1],
                                               "value": val})
        elif role == "diagnostics":
            for st in msg.status:
                vals, level = diagnostic_values(st)
                d = self.diag.setdefault(str(st.name), {
                    "hardware_id": str(st.hardware_id), "n": 0, "max_level": 0,
                    "n_warn": 0, "n_error": 0, "last_message": "", "values": {},
                    "t_last": None})
                d["n"] += 1
                d["max_level"] = max(d["max_level"], level)
                d["n_warn"] += level == 1
                d["n_error"] += level >= 2
                if level >= 1:
                    d["last_problem"] = {"t": t_log, "level": level, "message": str(st.message)}
                d["last_message"] = str(st.message)
                d["values"] = vals
                d["t_last"] = t_log
        elif role == "metrics":
            try:
                self.last_metrics = json.loads(msg.data)
            except ValueError:
                self.problems.append(f"supervisor/metrics at t={t_log:.3f} s is not JSON")

    def _event(self, ev, t_log):
        t = ev.get("t")
        if not isinstance(t, (int, float)) or isinstance(t, bool) or not math.isfinite(t):
            t = t_log
            ev = dict(ev, t_from_log=True)
        ev = dict(ev, t=float(t), type=str(ev.get("type", "unknown")))
        self.noise.event(ev)
        if len(self.events) < _MAX_EVENTS:
            self.events.append(ev)
        else:
            self.n_events_dropped += 1
        kind = ev["type"]
        if kind == "state" and isinstance(ev.get("to"), str):
            if not self._have_state_events:
                self._have_state_events = True
                # drop what the state topic said; start from the state this event leaves
                self.states = [x for x in self.states if x[2] == "events"]
                if not self.states and isinstance(ev.get("from"), str) and ev["from"]:
                    t0 = self._t_of_log(self.first_log) if self.first_log is not None else ev["t"]
                    self.states = [(min(t0, ev["t"]), ev["from"], "events (from)")]
                self._state_t = np.array([x[0] for x in self.states])
                self._state_names = [x[1] for x in self.states]
            self._state_change(ev["t"], ev["to"], "events")
        if kind in _DISTURBANCES:
            st = self.cfg["settling"]
            for w in self.windows_open:          # the next disturbance ends the previous window
                w.t_end = min(w.t_end, ev["t"])
            w = _Window(ev, ev["t"], st["pre_s"], st["max_window_s"])
            t_ring, x_ring = self._truth_ring
            if t_ring.size:
                w.add(t_ring, x_ring)
            self.windows_open.append(w)

    def _state_change(self, t, state, source):
        """Insert a state change in time order; the same change from the other source
        (within 1 s) is merged, keeping the event's exact time."""
        if not state:
            return
        t = float(t)
        times = [x[0] for x in self.states]
        pos = bisect.bisect_right(times, t)
        if pos > 0 and self.states[pos - 1][1] == state:
            return
        if pos < len(self.states) and self.states[pos][1] == state and self.states[pos][0] - t < 1.0:
            self.states[pos] = (t, state, source if source == "events" else self.states[pos][2])
        else:
            self.states.insert(pos, (t, state, source))
        self._state_t = np.array([x[0] for x in self.states])
        self._state_names = [x[1] for x in self.states]

    def _state_index(self, t):
        """Index into self._state_names for sample times t (-1: before any state)."""
        if not self._state_names:
            return np.full(t.shape, -1)
        return np.searchsorted(self._state_t, t, side="right") - 1

    def _states_at(self, t):
        """State name per sample time (``UNKNOWN`` before the first state)."""
        names = np.array(list(self._state_names) + ["UNKNOWN"], dtype=object)
        return names[self._state_index(np.asarray(t))]

    # ------------------------------------------------------------- samples
    def _signals(self, role, values):
        if role == "truth":
            names = self.names["truth"]
            stage = "L3" if any(n.startswith("L3.") for n in names) else names[-1].split(".")[0]
            idx = [i for i, n in enumerate(names) if n.startswith(stage + ".")]
            if self._tm_names is None:
                self._tm_names = [names[i] for i in idx]
            return "testmass", values[:, idx]
        return role, values

    def _samples(self, role, logs, stamps, values):
        t = stamps * 1e-9
        if self.t_first_stamp is None or t[0] < self.t_first_stamp:
            self.t_first_stamp = float(t.min())
        self.t_last_stamp = max(self.t_last_stamp or -math.inf, float(t.max()))
        sig, x = self._signals(role, values)
        bad = ~np.isfinite(x).all(axis=1)
        if bad.any():
            self.n_nonfinite[sig] += int(bad.sum())
        if role == "osem":
            self._osem_index(stamps, logs)
        elif role == "drive":
            self._latency(stamps, logs)
        env = self.envelopes.get(sig)
        if env is None:
            env = self.envelopes[sig] = Envelope(x.shape[1], self.cfg["plots"]["overview_bin_s"])
        env.add(t, x)
        if sig == "testmass":
            for w in self.windows_open:
                w.add(t, x)
            pre = self.cfg["settling"]["pre_s"]
            rt, rx = self._truth_ring
            if rx is None:
                rt, rx = t, x
            else:
                rt, rx = np.concatenate([rt, t]), np.concatenate([rx, x])
            keep = rt >= rt.max() - pre
            self._truth_ring = (rt[keep], rx[keep])
            self._close_windows(float(t.max()))
            self.noise.feed(t, x, self.fs_of.get(role), self._tm_names, self._states_at)
        self._per_state(sig, t, x, self.fs_of.get(role))

    def _per_state(self, sig, t, x, fs):
        si = self._state_index(t)
        dt = 1.0 / fs if fs else None
        # split into runs of one state without gaps
        cut = np.flatnonzero(np.diff(si) != 0) + 1
        if dt:
            cut = np.union1d(cut, np.flatnonzero(np.diff(t) > 1.5 * dt) + 1)
        bounds = np.concatenate([[0], cut, [t.size]]).astype(int)
        for a, b in zip(bounds[:-1], bounds[1:]):
            if b <= a:
                continue
            state = self._state_names[si[a]] if si[a] >= 0 else "UNKNOWN"
            s = self.stats.get((sig, state))
            if s is None:
                s = self.stats[(sig, state)] = RunningStats(x.shape[1])
            s.add(x[a:b])          # 'all' is merged from the states at the end
            if fs and sig != "testmass":     # the test mass: NoiseSpectra (pre-whitened)
                # 'all' is the average over every state's segments (merged at the end)
                self._welch_feed((sig, state), t[a:b], x[a:b], dt, fs)

    def _welch_feed(self, key, t, x, dt, fs):
        w = self.welch.get(key)
        if w is None:
            wc = self.cfg["welch"]
            w = self.welch[key] = StreamingWelch(
                fs, pow2_segment(fs, wc["segment_s"]), x.shape[1], overlap=wc["overlap"])
        last = self._welch_last.get(key)
        if last is not None and not (0 < t[0] - last <= 1.5 * dt):
            w.gap()
        w.feed(x)
        self._welch_last[key] = float(t[-1])

    def _osem_index(self, stamps, logs):
        s0, l0 = self._osem_recent
        s = np.concatenate([s0, stamps])
        lg = np.concatenate([l0, logs])
        order = np.argsort(s, kind="stable")
        s, lg = s[order], lg[order]
        keep = max(0, s.size - 65536)            # bounded: ~2 min at 512 Hz
        self._osem_recent = (s[keep:], lg[keep:])

    def _latency(self, stamps, logs):
        s, lg = self._osem_recent
        if s.size == 0:
            self.n_drive_unmatched += stamps.size
            return
        pos = np.clip(np.searchsorted(s, stamps), 0, s.size - 1)
        match = s[pos] == stamps
        # A drive stamped on an osem already answered is a repeat, not an answer: e.g. the
        # damping node's stale ramp, stamped on the last osem's stamp once a lockstep
        # clock has stopped. Drives need not come in stamp order (the bag is in log-time
        # order, and lockstep log times tie), so the answered stamps are remembered
        # (the most recent ANSWERED_WINDOW of them, as the osem index).
        m = stamps[match]
        first = np.zeros(m.size, dtype=bool)
        first[np.unique(m, return_index=True)[1]] = True
        first &= ~np.isin(m, self._answered)
        self._answered = np.concatenate([self._answered, m[first]])[-ANSWERED_WINDOW:]
        idx = np.flatnonzero(match)[first]
        self.n_drive_matched += int(first.sum())
        self.n_drive_repeated += int((~first).sum())
        self.n_drive_unmatched += int((~match).sum())
        self.latency.add((logs[idx] - lg[pos[idx]]) * 1e-9)

    # -------------------------------------------------------------- settling
    def _close_windows(self, t_now):
        still = []
        for w in self.windows_open:
            if t_now >= w.t_end:
                self._measure(w)
            else:
                still.append(w)
        self.windows_open = still

    def _measure(self, w):
        names = self._tm_names or []
        t, x = w.arrays(len(names))
        st = self.cfg["settling"]
        ev = w.event
        rec = {"event": ev.get("type"), "t": w.t0, "dof": ev.get("dof"), "channels": {}}
        if t.size == 0:
            rec["note"] = "no test-mass samples after this event"
            self.windows_done.append({"result": rec, "t": t, "x": x, "names": names})
            return
        pre = t < w.t0
        base = x[pre].mean(axis=0) if pre.sum() >= 2 else x[0]
        noise = x[pre].std(axis=0) if pre.sum() >= 8 else np.full(x.shape[1], np.nan)
        t_end = min(w.t_end, float(t[-1]))
        for i, n in enumerate(names):
            r = settling_times(t, x[:, i], w.t0, fractions=st["fractions"], baseline=base[i],
                               t_end=t_end, min_quiet_s=st["min_quiet_s"])
            ch = {"peak": r["peak"], "t_peak": r["t_peak"], "noise_rms": float(noise[i])}
            # a threshold below ~3x the pre-event motion cannot be resolved in this run
            ch["noise_limited"] = bool(np.isfinite(noise[i]) and
                                       min(st["fractions"]) * r["peak"] < 3.0 * noise[i])
            for f, v in r["fractions"].items():
                key = "t_2pct" if abs(f - 0.02) < 1e-12 else (
                    "t_1e" if abs(f - math.exp(-1)) < 1e-9 else f"t_{f:g}")
                ch[key] = v["t"]
                ch[key + "_settled"] = v["settled"]
            e = envelope_settling_time(t, x[:, i], w.t0, fraction=min(st["fractions"]),
                                       baseline=base[i], t_end=t_end,
                                       min_quiet_s=st["min_quiet_s"])
            ch["t_2pct_envelope"] = e["t"]
            ch["t_2pct_envelope_settled"] = e["settled"]
            rec["channels"][n] = ch
        dof = ev.get("dof")
        primary = None
        if isinstance(dof, str):
            cand = [n for n in names if n.endswith("." + dof)]
            primary = cand[0] if cand else None
        if primary is None and rec["channels"]:
            primary = max(rec["channels"], key=lambda n: rec["channels"][n]["peak"])
        rec["primary"] = primary
        rec["window_s"] = t_end - w.t0
        mp = int(self.cfg["plots"]["max_points"])
        step = max(1, t.size // mp)
        # copies: a strided view would keep the whole full-rate window alive
        self.windows_done.append({"result": rec, "t": t[::step].copy(), "x": x[::step].copy(),
                                  "names": names})

    # ---------------------------------------------------------------- output
    def finish(self, bag_info=None):
        """Process what is buffered and return the results (a JSON-ready dict)."""
        self._flush()
        for w in self.windows_open:
            self._measure(w)
        self.windows_open = []
        res = {"schema": "quad-review/1", "namespace": self.namespace}
        if bag_info:
            res["bag"] = bag_info
        dur = ((self.last_log - self.first_log) * 1e-9) if self.first_log is not None else 0.0
        res["duration_s"] = dur
        res["t_start_s"] = self.t_first_stamp
        res["t_end_s"] = self.t_last_stamp
        res["sample_rate_hz"] = self.fs
        res["sample_rates_hz"] = dict(self.fs_of)
        res["topics"] = {
            t: {"type": i.msgtype, "count": i.count, "role": self.role_of.get(t)}
            for t, i in sorted(self.bag_topics.items())}
        res["events"] = self.events
        res["n_events_dropped"] = self.n_events_dropped
        res["kicks"] = [e for e in self.events if e["type"] == "kick"]
        res["trips"] = [e for e in self.events if e["type"] == "trip"]
        res["watchdog"] = [e for e in self.events if e["type"] == "watchdog"]
        res["law_switches"] = [e for e in self.events if e["type"] == "law_switch"]
        res["gain_changes"] = [e for e in self.events if e["type"] == "gain_state"] + [
            dict(p, type="parameter") for p in self.param_changes if "gain" in p["name"]]
        res["parameter_changes"] = self.param_changes
        res["n_parameters_declared"] = self.n_param_new
        res["n_parameter_sets_unchanged"] = self.n_param_unchanged
        res["states"] = self._state_intervals()
        res["settling"] = [d["result"] for d in self.windows_done]
        res["rms"] = self._rms()
        self.noise.finish(self._states_at)
        self.noise_regimes = self.noise.regimes()
        self.noise_states = self.noise.per_state()
        res["asd_at_10hz"], self.spectra = self._asd()
        res["noise_spectra"] = self._noise_summary()
        if self.budget_provider is not None:
            self.budget_cmp = self._budget_comparison()
            res["budget_comparison"] = self.budget_cmp
            for p in getattr(self.budget_provider, "problems", []):
                if p not in self.problems:
                    self.problems.append(p)
        res["latency"] = dict(self.latency.summary(), n_drive_matched=self.n_drive_matched,
                              n_drive_unmatched=self.n_drive_unmatched,
                              n_drive_repeated=self.n_drive_repeated,
                              n_osem_unanswered=max(0, self.n_msgs["osem"] - self.n_drive_matched)
                              if self.n_msgs["drive"] else None)
        res["missed_cycles"] = self._missed()
        res["diagnostics"] = self.diag
        res["supervisor_metrics_last"] = self.last_metrics
        res["nonfinite_samples"] = dict(self.n_nonfinite)
        res["problems"] = self.problems
        return res

    def _state_intervals(self):
        out = []
        end = self.t_last_stamp
        if end is None and self.last_log is not None:
            end = self._t_of_log(self.last_log)
        for i, (t, s, src) in enumerate(self.states):
            t1 = self.states[i + 1][0] if i + 1 < len(self.states) else end
            out.append({"state": s, "t": t, "t_end": t1,
                        "duration_s": (t1 - t) if t1 is not None else None, "source": src})
        return out

    def _names_of(self, sig):
        return {"osem": self.names["osem"], "drive": self.names["drive"],
                "testmass": self._tm_names or []}[sig]

    def _rms(self):
        out = {}
        merged = {}
        for (sig, state), s in sorted(self.stats.items()):
            out.setdefault(state, {})[sig] = s.summary(self._names_of(sig))
            if sig not in merged:
                merged[sig] = RunningStats(s.m)
            merged[sig].merge(s)
        for sig, s in merged.items():
            out.setdefault("all", {})[sig] = s.summary(self._names_of(sig))
        return out

    def _asd(self):
        f0 = self.cfg["welch"]["asd_at_hz"]
        req = self.cfg["requirements"]
        at, spectra = {}, {}
        sums = {}
        for (sig, state), w in sorted(self.welch.items()):
            f, a = w.result()
            if f is None:
                continue
            spectra[(sig, state)] = (f, a, w.n_segments)
            acc = sums.setdefault(sig, [f, np.zeros_like(a), 0])
            acc[1] += a ** 2 * w.n_segments
            acc[2] += w.n_segments
        for sig, (f, psd_sum, n) in sums.items():
            spectra[(sig, "all")] = (f, np.sqrt(psd_sum / n), n)
        tm_states = sorted({st for (sig, st) in self.stats if sig == "testmass"})
        if tm_states:
            for state in tm_states + ["all"]:
                at.setdefault(state, {})["testmass"] = self._testmass_at(state, f0)
        for (sig, state), (f, a, nseg) in sorted(spectra.items()):
            i = int(np.argmin(np.abs(f - f0)))
            names = self._names_of(sig)
            d = {"f_hz": float(f[i]), "n_segments": int(nseg)}
            for j, n in enumerate(names):
                d[n] = float(a[i, j])
                lim = req["limits_at_10hz"].get(n)
                if lim is not None:
                    d[n + "_limit"] = float(lim * (f[i] / req["reference_hz"]) ** req["slope"])
                    d[n + "_ratio"] = float(a[i, j] / d[n + "_limit"])
            at.setdefault(state, {})[sig] = d
        return at, spectra

    def _testmass_at(self, state, f0):
        """The test-mass noise at ``f0`` of a state's noise-only stretches (HDR)."""
        ns = self.cfg["noise_spectrum"]
        req = self.cfg["requirements"]
        h = self.noise_states.get(state)
        d = {"f_hz": float(f0), "method": "hdr", "n_segments": 0}
        if h is None:
            d["note"] = (f"no noise-only stretch of {min(ns['segment_s']):g} s (transients "
                         "excluded: docs/review.md)")
            return d
        a = h.at(f0, float(ns["at_band_rel"]))
        d.update({"band_hz": list(a["band_hz"]), "n_segments": h.n_segments,
                  "segment_s": h.segment_s})
        i = int(np.argmin(np.abs(h.f - f0)))
        for j, n in enumerate(self._tm_names or []):
            ok = bool(a["resolved"][j])
            d[n] = float(a["asd"][j]) if ok else None
            d[n + "_floor"] = float(a["floor"][j])
            d[n + "_below_floor"] = not ok
            d[n + "_order"] = int(h.order[i, j])
            lim = req["limits_at_10hz"].get(n)
            if lim is not None:
                d[n + "_limit"] = float(lim * (f0 / req["reference_hz"]) ** req["slope"])
                d[n + "_ratio"] = float(a["asd"][j] / d[n + "_limit"]) if ok else None
        return d

    def _noise_summary(self):
        out = []
        for key, h in sorted(self.noise_regimes.items()):
            out.append({"state": key[0], "law": key[1], "gain_state": key[2],
                        "label": regime_label(key),
                        "noise_only_s": self.noise.n_noise_samples.get(key, 0) / self.noise.fs,
                        "n_segments": h.n_segments if h else 0,
                        "segment_s": h.segment_s if h else None,
                        "sample_rate_hz": self.noise.fs})
        return out

    def _budget_comparison(self):
        """Per regime: the budget of the law and gain state that ran, and the ratios."""
        out = []
        for key, h in sorted(self.noise_regimes.items()):
            state, law, gain = key
            rec = {"state": state, "law": law, "gain_state": gain, "label": regime_label(key),
                   "n_segments": h.n_segments if h else 0,
                   "segment_s": h.segment_s if h else None, "budget": None}
            if h is None:
                rec["problem"] = "no noise-only stretch long enough for a segment"
                out.append(rec)
                continue
            b = self.budget_provider(law, gain, self.noise.fs)
            if b is None:
                rec["problem"] = f"no budget for law {law!r}, gain state {gain!r}"
                out.append(rec)
                continue
            rec["budget"] = {k: b.get(k) for k in ("law", "gain_state", "suspension",
                                                    "sample_rate_hz")}
            rec["budget_ratio"] = budget_compare(h, b, self._tm_names or [],
                                                 float(self.cfg["noise_spectrum"]["at_band_rel"]))
            rec["summary"] = ratio_summary(rec["budget_ratio"])
            self.budget_docs[rec["label"]] = b          # for the figures
            out.append(rec)
        return out

    def _missed(self):
        out = {}
        for name, d in self.diag.items():
            v = d["values"]
            if "missed_cycles" in v:
                rec = {}
                for k in ("cycles", "missed_cycles"):
                    try:
                        rec[k] = int(float(v[k])) if k in v else None
                    except ValueError:
                        rec[k] = None
                if rec.get("cycles"):
                    rec["missed_fraction"] = (rec.get("missed_cycles") or 0) / rec["cycles"]
                out[name] = rec
        return out


def review_bag(path, config=None, namespace=None, progress=False, budgets=None):
    """Review a bag in one streaming pass.

    Parameters
    ----------
    path : str or Path
        Bag directory or storage file.
    config : dict, optional
        ``review`` settings; ``config/review.yaml`` if omitted.
    namespace : str, optional
    progress : bool
        Show a tqdm progress bar (on stderr).
    budgets : callable, optional
        Budget provider (see :class:`Reviewer`).

    Returns
    -------
    results : dict
        JSON-ready numbers (schema in docs/review.md).
    reviewer : Reviewer
        Holds the plot data (spectra, envelopes, response windows).

    Raises
    ------
    BagError
        The path is not a readable bag at all.
    """
    reader = BagReader(path)
    try:
        topics = reader.topics
        rv = Reviewer(topics, config=config, namespace=namespace, budgets=budgets)
        total = sum(i.count or 0 for t, i in topics.items() if t in set(rv.read_topics))
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=total or None, unit="msg", unit_scale=True, desc="review",
                       leave=False)
        for block in reader.batches(topics=rv.read_topics):
            k = 0
            for topic, (logs, raws) in block.items():
                rv.feed_batch(topic, logs, raws)
                k += len(raws)
            rv.maybe_flush()
            if bar is not None:
                bar.update(k)
        if bar is not None:
            bar.close()
        info = {"path": str(path), "storage": reader.storage, "mode": reader.mode,
                "truncated": reader.truncated, "message_count": reader.message_count}
        res = rv.finish(bag_info=info)
        res["problems"] = list(reader.problems) + res["problems"]
        if reader.message_count == 0:
            res["problems"].insert(0, "the bag holds no messages")
        return res, rv
    finally:
        reader.close()
