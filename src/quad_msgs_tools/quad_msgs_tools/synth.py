"""Synthesise a suite-like bag with known content, for tests and benchmarks.

The run is not physics: the test mass answers each kick with a decaying sinusoid
``a exp(-t/tau) sin(2 pi f t)`` in the kicked DOF (and 1 % of it in the others), plus
white noise; the OSEMs see the top mass, the drive is ``-gain * osem`` stamped with the
OSEM sample it answers, and the sparse topics (events, supervisor state, diagnostics,
parameter events) follow the contract in docs/architecture.md. Because the content is
known exactly, the review's numbers can be checked against closed forms.
"""

import json
import math

import numpy as np

from .bag import BagWriter, typestore
from .conventions import DEFAULT_NAMESPACE, DOFS, OSEM_NAMES, euler_channels
from .messages import JointStateBatchEncoder

__all__ = ["synth_run", "SUITE_TOPICS"]

#: role -> (relative topic, message type) written by :func:`synth_run`
SUITE_TOPICS = {
    "osem": ("osem", "sensor_msgs/msg/JointState"),
    "drive": ("drive", "sensor_msgs/msg/JointState"),
    "wrench": ("damping/wrench", "geometry_msgs/msg/WrenchStamped"),
    "truth": ("truth", "sensor_msgs/msg/JointState"),
    "state": ("supervisor/state", "std_msgs/msg/String"),
    "metrics": ("supervisor/metrics", "std_msgs/msg/String"),
    "events": ("events", "std_msgs/msg/String"),
    "diagnostics": ("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray"),
    "parameter_events": ("/parameter_events", "rcl_interfaces/msg/ParameterEvent"),
}


def _abs(ns, rel):
    return rel if rel.startswith("/") else ns.rstrip("/") + "/" + rel


class _WrenchEncoder:
    def __init__(self):
        from geometry_msgs.msg import WrenchStamped
        from rclpy.serialization import serialize_message
        m = WrenchStamped()
        marker = 1.2345678e-300
        m.wrench.force.x = marker
        raw = bytes(serialize_message(m))
        self.off = raw.find(np.float64(marker).tobytes())
        tmpl = np.frombuffer(raw, dtype=np.uint8).copy()
        tmpl[self.off:self.off + 8] = 0
        self.tmpl = tmpl
        self.L = len(raw)

    def encode(self, stamps, values):
        k = stamps.size
        buf = np.tile(self.tmpl, (k, 1))
        sec, nsec = np.divmod(stamps, 1_000_000_000)
        buf[:, 4:8] = sec.astype("<i4").view(np.uint8).reshape(k, 4)
        buf[:, 8:12] = nsec.astype("<u4").view(np.uint8).reshape(k, 4)
        buf[:, self.off:self.off + 48] = values.astype("<f8").view(np.uint8).reshape(k, 48)
        data = buf.tobytes()
        return [data[i * self.L:(i + 1) * self.L] for i in range(k)]


def _string(text):
    ts = typestore()
    return bytes(ts.serialize_cdr(ts.types["std_msgs/msg/String"](data=text),
                                  "std_msgs/msg/String"))


def _diag(stamp_ns, name, values, level=0, message="ok", hw=DEFAULT_NAMESPACE):
    ts = typestore()
    T = ts.types
    sec, nsec = divmod(int(stamp_ns), 1_000_000_000)
    st = T["diagnostic_msgs/msg/DiagnosticStatus"](
        level=level, name=name, message=message, hardware_id=hw,
        values=[T["diagnostic_msgs/msg/KeyValue"](key=k, value=str(v)) for k, v in values.items()])
    arr = T["diagnostic_msgs/msg/DiagnosticArray"](
        header=T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec),
                                        frame_id=""), status=[st])
    return bytes(ts.serialize_cdr(arr, "diagnostic_msgs/msg/DiagnosticArray"))


def _param_event(stamp_ns, node, name, value):
    ts = typestore()
    T = ts.types
    sec, nsec = divmod(int(stamp_ns), 1_000_000_000)
    if isinstance(value, str):
        pv = T["rcl_interfaces/msg/ParameterValue"](
            type=4, bool_value=False, integer_value=0, double_value=0.0, string_value=value,
            byte_array_value=np.zeros(0, np.uint8), bool_array_value=np.zeros(0, bool),
            integer_array_value=np.zeros(0, np.int64), double_array_value=np.zeros(0),
            string_array_value=[])
    else:
        pv = T["rcl_interfaces/msg/ParameterValue"](
            type=3, bool_value=False, integer_value=0, double_value=float(value), string_value="",
            byte_array_value=np.zeros(0, np.uint8), bool_array_value=np.zeros(0, bool),
            integer_array_value=np.zeros(0, np.int64), double_array_value=np.zeros(0),
            string_array_value=[])
    ev = T["rcl_interfaces/msg/ParameterEvent"](
        stamp=T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec), node=node,
        new_parameters=[], changed_parameters=[T["rcl_interfaces/msg/Parameter"](name=name, value=pv)],
        deleted_parameters=[])
    return bytes(ts.serialize_cdr(ev, "rcl_interfaces/msg/ParameterEvent"))


def synth_run(path, duration_s=60.0, fs=512.0, storage="mcap", namespace=DEFAULT_NAMESPACE,
              kicks=((10.0, "L", 1e-6),), tau_s=6.0, mode_hz=0.45, noise=1e-12,
              states=((0.0, "SAFE"), (1.0, "DAMPING"), (40.0, "DAMPED")),
              law_switches=((30.0, "velocity", "modal"),), gain_changes=((35.0, "damping", "low_noise"),),
              watchdogs=(), trips=(), log_offset_s=1000.0, latency_s=3e-4, diag_period_s=1.0,
              missed_every=0, roles=None, seed=0, block_s=1.0, bad_event_at=None,
              flush_period_s=1.0, stop_after_s=None, truth_decimation=1,
              osem_names=OSEM_NAMES):
    """Write a synthetic run of the suite's topics to a new bag.

    Parameters
    ----------
    path : str or Path
        Bag directory to create.
    duration_s, fs : float
        Length [s] and sample rate [Hz] of the per-sample topics.
    storage : {'mcap', 'sqlite3'}
    namespace : str
    kicks : sequence of (t [s], dof, amplitude [m or rad])
        Each starts ``a exp(-(t-tk)/tau) sin(2 pi f (t-tk))`` in ``L3.<dof>``.
    tau_s, mode_hz : float
        Decay time [s] and frequency [Hz] of the responses.
    noise : float
        Rms of the white noise on every channel [m].
    states, law_switches, gain_changes, watchdogs, trips : sequences
        ``(t, state)``, ``(t, from, to)``, ``(t, from, to)``, ``(t, reason)``, ``(t, reason)``.
    log_offset_s : float
        Recorder clock minus sample clock [s] (log time = stamp + offset + latency).
    latency_s : float
        Delay of each ``drive`` after its ``osem`` [s].
    missed_every : int
        Simulator diagnostics count one missed cycle every this many cycles (0: none).
    roles : iterable of str, optional
        Subset of :data:`SUITE_TOPICS` to write (all by default).
    bad_event_at : float, optional
        Also write a malformed (non-JSON) event at this time [s].
    stop_after_s : float, optional
        Stop writing at this time without closing the bag (for crash tests).
    truth_decimation : int
        Write ``truth`` for every N-th sample only (as the simulator's option).
    osem_names : sequence of str
        The six channel names of ``osem`` and ``drive`` (a suspension's OSEM layout).

    Returns
    -------
    dict
        What was written: ``kicks``, ``events`` (JSON dicts), ``n_messages``, ``responses``
        (function t -> L3 values, for offline comparisons).
    """
    rng = np.random.default_rng(seed)
    roles = set(SUITE_TOPICS) if roles is None else set(roles)
    names_t = euler_channels()
    enc_osem = JointStateBatchEncoder(osem_names, "position")
    enc_drive = JointStateBatchEncoder(osem_names, "effort")
    enc_truth = JointStateBatchEncoder(names_t, "position")
    enc_w = _WrenchEncoder()
    off_ns = int(round(log_offset_s * 1e9))
    lat_ns = int(round(latency_s * 1e9))

    def response(t):
        """(k, 6) L3 values at times t (noise-free)."""
        y = np.zeros((t.size, 6))
        for tk, dof, a in kicks:
            d = DOFS.index(dof)
            s = np.clip(t - tk, 0, None)
            r = np.where(t >= tk, a * np.exp(-s / tau_s) * np.sin(2 * math.pi * mode_hz * s), 0.0)
            y[:, d] += r
            y[:, [i for i in range(6) if i != d]] += 0.01 * r[:, None]
        return y

    events = []
    for t, st in states:
        prev = events and [e for e in events if e["type"] == "state"]
        events.append({"type": "state", "t": t, "from": prev[-1]["to"] if prev else None,
                       "to": st, "node": "supervisor"})
    for tk, dof, a in kicks:
        events.append({"type": "kick", "t": tk, "dof": dof, "size": a, "kind": "impulse",
                       "stage": "M0", "node": "sim"})
    for t, a, b in law_switches:
        events.append({"type": "law_switch", "t": t, "from": a, "to": b, "ramp_time_s": 1.0,
                       "node": "damping"})
    for t, a, b in gain_changes:
        events.append({"type": "gain_state", "t": t, "from": a, "to": b, "node": "damping"})
    for t, reason in watchdogs:
        events.append({"type": "watchdog", "t": t, "reason": reason, "age_s": 0.05,
                       "node": "damping"})
    for t, reason in trips:
        events.append({"type": "trip", "t": t, "reason": reason, "channel": "F1",
                       "node": "supervisor"})
    events.sort(key=lambda e: e["t"])

    sparse = []    # (log_ns, role, raw)
    for e in events:
        ns = int(round(e["t"] * 1e9)) + off_ns + lat_ns
        sparse.append((ns, "events", _string(json.dumps(e))))
        if e["type"] == "state":
            sparse.append((ns + 1000, "state", _string(e["to"])))
        if e["type"] == "law_switch":
            sparse.append((ns + 2000, "parameter_events",
                           _param_event(ns - off_ns, "/quad/damping", "law", e["to"])))
        if e["type"] == "gain_state":
            sparse.append((ns + 2000, "parameter_events",
                           _param_event(ns - off_ns, "/quad/damping", "gain_state", e["to"])))
    if bad_event_at is not None:
        sparse.append((int(bad_event_at * 1e9) + off_ns, "events", _string("{oops")))
    n_cycles = 0
    for i in range(int(duration_s / diag_period_s) + 1):
        t = i * diag_period_s
        n_cycles = int(t * fs)
        missed = n_cycles // missed_every if missed_every else 0
        sparse.append((int(t * 1e9) + off_ns + 5000, "diagnostics",
                       _diag(int(t * 1e9), "sim", {"cycles": n_cycles, "missed_cycles": missed,
                                                   "rate_hz": fs})))
        sparse.append((int(t * 1e9) + off_ns + 6000, "metrics", _string(json.dumps({"t": t}))))
    sparse = [s for s in sparse if s[1] in roles]
    sparse.sort(key=lambda s: s[0])

    n = int(round(duration_s * fs))
    gain = 5.0
    n_written = 0
    w = BagWriter(path, storage=storage, flush_period_s=flush_period_s)
    for role in sorted(roles):
        rel, mt = SUITE_TOPICS[role]
        w.add_topic(_abs(namespace, rel), mt)
    topic = {r: _abs(namespace, SUITE_TOPICS[r][0]) for r in SUITE_TOPICS}
    si = 0
    per_block = max(1, int(round(block_s * fs)))
    for k0 in range(0, n, per_block):
        k1 = min(n, k0 + per_block)
        k = np.arange(k0, k1)
        stamps = np.round(k * (1e9 / fs)).astype(np.int64)
        t = stamps * 1e-9
        if stop_after_s is not None and t[0] >= stop_after_s:
            return {"events": events, "n_messages": n_written, "response": response,
                    "writer": w}
        y = response(t)
        truth = rng.normal(0, noise, (k.size, 24))
        truth[:, 18:24] += y
        truth[:, 0:6] += 30 * y                      # the top mass moves more
        osem = truth[:, 0:6] + rng.normal(0, noise, (k.size, 6))
        drive = -gain * osem
        log = stamps + off_ns
        batch = []
        if "osem" in roles:
            batch += list(zip(log, ["osem"] * k.size, enc_osem.encode(stamps, osem)))
        if "truth" in roles:
            sel = (k % int(truth_decimation)) == 0
            batch += list(zip(log[sel] + 100, ["truth"] * int(sel.sum()),
                              enc_truth.encode(stamps[sel], truth[sel])))
        if "drive" in roles:
            batch += list(zip(log + lat_ns, ["drive"] * k.size, enc_drive.encode(stamps, drive)))
        if "wrench" in roles:
            batch += list(zip(log + lat_ns + 100, ["wrench"] * k.size,
                              enc_w.encode(stamps, drive)))
        t_hi = int(log[-1]) + 1_000_000_000 // int(fs)
        while si < len(sparse) and sparse[si][0] < t_hi:
            batch.append(sparse[si])
            si += 1
        batch.sort(key=lambda b: b[0])
        for ln, role, raw in batch:
            w.write(topic[role], int(ln), raw)
        n_written += len(batch)
    for ln, role, raw in sparse[si:]:
        w.write(topic[role], int(ln), raw)
        n_written += 1
    w.close()
    return {"events": events, "n_messages": n_written, "response": response}
