"""Read a measurement bag and cut its excitation records (pure: rosbags, no rclpy).

From the bag: ``osem`` (sensor_msgs/JointState, position = OSEM readings [m]),
``drive`` (JointState, effort = coil forces [N], stamped with the OSEM sample it
answers), both named by the suspension's OSEM layout (in any order; the suite's F1..SD
are read as the layout's channels in its order), and ``events`` (std_msgs/String JSON).
The two streams are aligned by stamp (drive ``k`` answers osem ``k``), converted to the
top-mass Euler basis with the suspension's nominal geometry (``y = inv(T) osem``,
``u = T.T f``) and cut at the excitation events::

    {"type": "excitation", "state": "start", "t": <stamp [s] of the first excited
     sample>, "kind": ..., "dofs": [...], "period_samples": N, "settle_periods": S,
     "periods": P, "lines_hz": {dof: [...]}, ...}
    {"type": "excitation", "state": "end", "t": ...}

A start event with ``period_samples`` and ``lines_hz`` is a periodic record (the
measured periods follow the settle periods); any other (noise, sweep) is a Welch record
from start to end. Every failure is an :class:`~quad_damping.ident.frf.IdentError` with a
one-line message.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from quad_msgs_tools.bag import BagError, BagReader, decode_cdr
from quad_msgs_tools.conventions import DOFS, OSEM_NAMES, TOPICS
from quad_msgs_tools.messages import JointStateBatchDecoder, MessageError
from quad_msgs_tools.review.core import detect_namespace

from .frf import (IdentError, bins_of_lines, estimate_frf, frf_welch, periodic_spectra)

__all__ = ["Record", "BagData", "load_bag", "record_spectra", "estimate_from_bag"]

_JS = "sensor_msgs/msg/JointState"
_STR = "std_msgs/msg/String"
#: Stamp jitter accepted between consecutive samples, as a fraction of the sample
#: period: stamps are exact multiples of 1/fs in lockstep and within microseconds in
#: real time, a lost sample is a whole period off.
_GAP_TOL = 0.25


@dataclass
class Record:
    """One excitation record, cut from the aligned Euler signals.

    Attributes
    ----------
    event : dict
        The start event as logged.
    start : int
        Index of the first excited sample in :attr:`BagData.u`.
    stop : int
        One past the last sample of the record.
    periodic : bool
        True for a multisine record (``period_samples`` and ``lines_hz`` given).
    """

    event: dict
    start: int
    stop: int
    periodic: bool
    #: periodic records with samples missing from the bag: the record on its sample
    #: grid (NaN where missing), (n_need, 6) each, and the measured periods (0-based,
    #: after the settle periods) that are complete; None when nothing is missing
    u_grid: object = None
    y_grid: object = None
    periods_used: object = None

    @property
    def kind(self):
        """The event's ``kind`` (``''`` when not given)."""
        return str(self.event.get("kind", ""))

    @property
    def dofs(self):
        """The excited DOFs, from ``dofs`` or the keys of ``lines_hz``."""
        return list(self.event.get("dofs") or list(self.event.get("lines_hz", {})))


@dataclass
class BagData:
    """Aligned Euler signals of a bag and its excitation records.

    Attributes
    ----------
    fs : float
        Sample rate from the median stamp step [Hz].
    t : numpy.ndarray, shape (n,)
        Stamps of the aligned samples [s].
    u : numpy.ndarray, shape (n, 6)
        Top-mass Euler drive ``T.T f`` [N, N m].
    y : numpy.ndarray, shape (n, 6)
        Top-mass Euler OSEM signals ``inv(T) osem`` [m, rad].
    records : list of Record
    namespace : str
    problems : list of str
        What the bag reader noted (truncation, undecodable messages).
    """

    fs: float
    t: np.ndarray
    u: np.ndarray
    y: np.ndarray
    records: list
    namespace: str
    problems: list = field(default_factory=list)


def _topic(ns, key):
    rel = TOPICS[key]
    return rel if rel.startswith("/") else (ns.rstrip("/") + "/" + rel if ns != "/" else "/" + rel)


def _decode_stream(chunks, names, fld, topic):
    """(stamps [ns] int64 (k,), values (k, 6)) of one JointState topic."""
    if not chunks:
        raise IdentError(f"{topic}: no messages")
    dec = None
    stamps, vals = [], []
    for raws in chunks:
        if dec is None:
            first = bytes(raws[0])
            try:
                msg_names = list(decode_cdr(first, _JS).name)
            except BagError as exc:
                raise IdentError(f"{topic}: first message does not decode: {exc}") from None
            # the layout's own names (what the topics carry), or the suite's slot names
            # F1..SD in the layout's order (bags recorded before the topics carried them)
            use = next((n for n in names if set(n) == set(msg_names)), None)
            if use is None:
                raise IdentError(f"{topic}: names {msg_names} are not the suspension's OSEM "
                                 f"channels {list(names[0])}")
            dec = JointStateBatchDecoder(use, fld, lambda b: decode_cdr(bytes(b), _JS))
        try:
            s, v, ok = dec.decode(raws)
        except (MessageError, BagError) as exc:
            raise IdentError(f"{topic}: messages do not decode: {exc}") from None
        stamps.append(s[ok])
        vals.append(v[ok])
    return np.concatenate(stamps), np.concatenate(vals)


def load_bag(path, suspension=None, namespace=None):
    """Read a measurement bag into aligned Euler signals and excitation records.

    Parameters
    ----------
    path : str or Path
        Bag directory or storage file.
    suspension : str, Path or Suspension, optional
        Whose OSEM geometry converts to Euler (default the aLIGO quad).
    namespace : str, optional
        Suspension namespace (detected from the topic names if omitted).

    Returns
    -------
    BagData

    Raises
    ------
    IdentError
        Not a readable bag, a missing topic, messages that do not decode, no
        excitation events, a record that runs past the data, misses samples or holds
        non-finite values.
    """
    from quad_plant_sim import suspension as qsus
    try:
        sus = qsus.load(suspension or qsus.DEFAULT_SUSPENSION)
    except ValueError as exc:            # ConfigError is a ValueError
        raise IdentError(str(exc)) from None
    geo = sus.geometry
    try:
        reader = BagReader(path)
    except BagError as exc:
        raise IdentError(f"{path}: {exc}") from None
    try:
        topics = reader.topics
        ns = namespace or detect_namespace(topics)
        if ns is None:
            raise IdentError(f"{path}: no suite topics (*/osem, */drive, */events) in the bag")
        want = {"osem": _topic(ns, "osem"), "drive": _topic(ns, "drive"),
                "events": _topic(ns, "events")}
        missing = [t for t in want.values() if t not in topics]
        if missing:
            raise IdentError(f"{path}: missing topic(s) {', '.join(missing)}")
        chunks = {k: [] for k in want}
        role = {t: k for k, t in want.items()}
        try:
            for block in reader.batches(topics=list(want.values())):
                for topic, (_logs, raws) in block.items():
                    chunks[role[topic]].append(raws)
        except BagError as exc:
            raise IdentError(f"{path}: {exc}") from None
        problems = list(reader.problems)
    except IdentError:
        raise
    except Exception as exc:             # rosbags / mcap errors on corrupt storage
        raise IdentError(f"{path}: cannot read the bag: {type(exc).__name__}: {exc}") from None
    finally:
        reader.close()

    names = [tuple(geo.names), tuple(OSEM_NAMES)]
    so, xo = _decode_stream(chunks["osem"], names, "position", want["osem"])
    sd, xd = _decode_stream(chunks["drive"], names, "effort", want["drive"])
    events = []
    for raws in chunks["events"]:
        for raw in raws:
            try:
                ev = json.loads(decode_cdr(bytes(raw), _STR).data)
            except (BagError, ValueError):
                continue                 # not our JSON: the review reports those
            if isinstance(ev, dict) and ev.get("type") == "excitation":
                events.append(ev)
    if not events:
        raise IdentError(f"{path}: no excitation events on {want['events']}")

    # drive k answers osem k: keep the samples with both (first of any duplicate stamp)
    so, io = np.unique(so, return_index=True)
    sd, idr = np.unique(sd, return_index=True)
    common, ia, ib = np.intersect1d(so, sd, assume_unique=True, return_indices=True)
    if common.size < 16:
        raise IdentError(f"{path}: only {common.size} osem samples have a drive answering them")
    osem, drive = xo[io][ia], xd[idr][ib]
    t = common * 1e-9
    dt = float(np.median(np.diff(t)))
    fs = 1.0 / dt
    S = geo.sensing_matrix(np.zeros((6, 6)))
    y = osem @ S.T
    u = geo.wrench_from_coils(drive)

    starts = sorted((e for e in events if e.get("state") == "start"), key=lambda e: e["t"])
    ends = sorted(float(e["t"]) for e in events if e.get("state") == "end" and "t" in e)
    if not starts:
        raise IdentError(f"{path}: excitation events but no 'start' event")
    records = []
    for ev in starts:
        records.append(_cut(ev, ends, t, u, y, fs, path))
        r = records[-1]
        if r.periods_used is not None:
            problems.append(
                f"excitation at t={float(ev['t']):.6f} s: samples missing from the bag; "
                f"measured periods {sorted(set(range(int(ev['periods']))) - set(r.periods_used))}"
                f" dropped, {len(r.periods_used)} used")
    return BagData(fs, t, u, y, records, ns, problems)


def _cut(ev, ends, t, u, y, fs, path):
    try:
        t0 = float(ev["t"])
    except (KeyError, TypeError, ValueError):
        raise IdentError(f"{path}: excitation start event without a time 't': {ev}") from None
    dt = 1.0 / fs
    i0 = int(np.searchsorted(t, t0 - 0.5 * dt))
    if i0 >= t.size or abs(t[i0] - t0) > 0.5 * dt:
        raise IdentError(f"{path}: excitation at t={t0:.6f} s: no aligned sample at that stamp")
    periodic = "period_samples" in ev and "lines_hz" in ev
    end_t = next((e for e in ends if e >= t0), None)
    if periodic:
        try:
            n_need = int(ev["period_samples"]) * (int(ev.get("settle_periods", 0))
                                                  + int(ev["periods"]))
        except (KeyError, TypeError, ValueError):
            raise IdentError(f"{path}: excitation at t={t0:.6f} s: bad period_samples / "
                             "settle_periods / periods") from None
        t_last = t0 + (n_need - 1) * dt
        if t[-1] < t_last - 0.5 * dt:
            raise IdentError(f"{path}: excitation at t={t0:.6f} s needs {n_need} samples, "
                             f"the bag ends {round((t_last - t[-1]) * fs)} samples before them")
        if end_t is not None and t_last > end_t + 0.5 * dt:
            raise IdentError(f"{path}: excitation at t={t0:.6f} s ended at {end_t:.6f} s, "
                             f"before its {n_need} samples")
        stop = int(np.searchsorted(t, t_last + 0.5 * dt))
        if stop - i0 != n_need or np.any(np.abs(np.diff(t[i0:stop]) - dt) > _GAP_TOL * dt):
            return _cut_with_gaps(ev, t, u, y, fs, path, i0, stop, n_need)
    else:
        if end_t is None:
            stop = t.size
        else:
            stop = int(np.searchsorted(t, end_t - 0.5 * dt))
    if stop - i0 < 16:
        raise IdentError(f"{path}: excitation at t={t0:.6f} s has only {stop - i0} samples")
    steps = np.diff(t[i0:stop])
    bad = np.abs(steps - dt) > _GAP_TOL * dt
    if np.any(bad):
        k = int(np.flatnonzero(bad)[0])
        raise IdentError(f"{path}: excitation at t={t0:.6f} s: samples missing after "
                         f"t={t[i0 + k]:.6f} s (step {steps[k] * 1e3:.3f} ms, expected "
                         f"{dt * 1e3:.3f} ms)")
    fin = np.isfinite(u[i0:stop]).all(1) & np.isfinite(y[i0:stop]).all(1)
    if not fin.all():
        k = int(np.flatnonzero(~fin)[0])
        raise IdentError(f"{path}: excitation at t={t0:.6f} s: non-finite osem or drive at "
                         f"t={t[i0 + k]:.6f} s")
    return Record(dict(ev), i0, stop, periodic)


def _cut_with_gaps(ev, t, u, y, fs, path, i0, stop, n_need):
    """A periodic record some of whose samples the bag lacks (a recorder that lagged
    behind a keep-last history): placed on its sample grid; the measured periods with
    a missing or non-finite sample are dropped. Each period is a whole period of the
    same steady state, so the complete ones average as well as contiguous ones do; at
    least two must remain (their scatter is the uncertainty)."""
    t0 = float(ev["t"])
    k = np.rint((t[i0:stop] - t0) * fs).astype(int)
    ok = (k >= 0) & (k < n_need) & (np.abs(t[i0:stop] - t0 - k / fs) <= _GAP_TOL / fs)
    ug = np.full((n_need, 6), np.nan)
    yg = np.full((n_need, 6), np.nan)
    ug[k[ok]] = u[i0:stop][ok]
    yg[k[ok]] = y[i0:stop][ok]
    N = int(ev["period_samples"])
    settle = int(ev.get("settle_periods", 0))
    used = []
    for p in range(int(ev["periods"])):
        a, b = (settle + p) * N, (settle + p + 1) * N
        if np.isfinite(ug[a:b]).all() and np.isfinite(yg[a:b]).all():
            used.append(p)
    if len(used) < 2:
        raise IdentError(f"{path}: excitation at t={t0:.6f} s: samples missing from the bag "
                         f"leave {len(used)} complete measured period(s) of {ev['periods']} "
                         "(2 needed)")
    return Record(dict(ev), i0, stop, True, ug, yg, used)


def record_spectra(data, record):
    """:class:`~quad_damping.ident.frf.PeriodicSpectra` of a periodic record.

    The excited lines are ``lines_hz`` mapped to DFT bins of one period (must lie on
    them); the measured periods start after ``settle_periods``.
    """
    ev = record.event
    N = int(ev["period_samples"])
    lines = {}
    # the exact bins when the event gives them (control/excitation.py does), else the
    # line frequencies mapped to bins (checked on the grid)
    given = ev.get("lines_bins") or ev["lines_hz"]
    for d, f in dict(given).items():
        if d not in DOFS:
            raise IdentError(f"excitation at t={ev['t']}: unknown DOF {d!r} in the lines")
        lines[d] = (np.asarray(f, dtype=int) if "lines_bins" in ev
                    else bins_of_lines(f, data.fs, N))
    settle = int(ev.get("settle_periods", 0))
    if record.periods_used is not None:       # samples missing: the complete periods
        sel = np.concatenate([np.arange((settle + p) * N, (settle + p + 1) * N)
                              for p in record.periods_used])
        return periodic_spectra(record.u_grid[sel], record.y_grid[sel], N, 0,
                                len(record.periods_used), lines, fs=data.fs)
    return periodic_spectra(data.u[record.start:record.stop], data.y[record.start:record.stop],
                            N, settle * N, int(ev["periods"]), lines, fs=data.fs)


def estimate_from_bag(data, order=2, nperseg=None):
    """The FRF of a bag's records.

    Periodic records (if any) are estimated together by
    :func:`~quad_damping.ident.frf.estimate_frf`; otherwise the longest noise or sweep
    record by :func:`~quad_damping.ident.frf.frf_welch` (``nperseg`` default: the
    largest power of two giving >= 16 segments at 50 % overlap, at most 8192).

    Returns
    -------
    Frf
    """
    per = [r for r in data.records if r.periodic]
    if per:
        frf = estimate_frf([record_spectra(data, r) for r in per], order=order)
    else:
        r = max(data.records, key=lambda r: r.stop - r.start)
        n = r.stop - r.start
        if nperseg is None:
            nperseg = 1 << max(3, min(13, int(np.floor(np.log2(2 * n / 17)))))
        frf = frf_welch(data.u[r.start:r.stop], data.y[r.start:r.stop], data.fs, nperseg)
    frf.meta.update({"namespace": data.namespace,
                     "records_t_s": [float(r.event["t"]) for r in (per or data.records)],
                     "kinds": sorted({r.kind for r in (per or data.records)})})
    return frf
