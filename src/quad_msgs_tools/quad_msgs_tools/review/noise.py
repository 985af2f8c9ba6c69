"""The review's test-mass noise: noise-only stretches, per regime, high dynamic range.

:class:`NoiseSpectra` is fed the test-mass samples (``truth``, stage L3) and the events
of a bag in streaming order and keeps, per *regime* -- supervisor state, the law that
ran and its gain state -- the pre-whitened Welch sums of
:class:`~quad_msgs_tools.review.spectrum.HdrWelch` for several segment lengths. Samples
enter a segment only if they are noise-only: not within the exclusion window of a kick,
trip or watchdog event (``exclude.disturbance_s``), of a law switch (its pre-roll and
cross-fade, ``2 x ramp_time_s``, then ``switch_s``), a gain-state change
(``gain_ramp_s + switch_s``) or a state change (``switch_s``), each from ``before_s``
before the event; nor in the first ``start_s`` of the bag. Samples are held back for
``hold_s`` so that an event that arrives just after its samples still excludes them.

Regimes: the law is that of the last ``law_switch`` event (before the first one, its
``from``, or the damping node's declared ``control_law`` parameter); the gain state
likewise from ``gain_state`` events / the ``gain_state`` parameter. In the supervisor
states SAFE and TRIPPED the damping node is disabled, so the law that ran is ``off``.

Pure numpy; no ROS.
"""

import bisect
import math

import numpy as np

from .spectrum import HdrWelch

__all__ = ["NoiseSpectra", "DISABLED_STATES", "regime_label"]

#: Supervisor states in which the damping node is disabled (zero drive).
DISABLED_STATES = ("SAFE", "TRIPPED")


def regime_label(key):
    """``'DAMPED: modal (damped)'`` for a regime key ``(state, law, gain_state)``."""
    state, law, gain = key
    return f"{state}: {law}" + (f" ({gain})" if gain and law != "off" else "")


class NoiseSpectra:
    """Streaming noise-only spectra of the test mass per regime (see module docstring).

    Parameters
    ----------
    cfg : dict
        The ``noise_spectrum`` section of the review settings.
    """

    def __init__(self, cfg):
        self.cfg = cfg
        ex = cfg["exclude"]
        self.before = float(ex["before_s"])
        self.hold_s = float(cfg["hold_s"])
        self.lengths_s = sorted((float(s) for s in cfg["segment_s"]), reverse=True)
        self.orders = tuple(int(d) for d in cfg["orders"])
        self.overlap = float(cfg["overlap"])
        self.excl = []                # (t0, t1) [s]
        self._laws = []               # (t, law) sorted
        self._gains = []
        self.law0 = None
        self.gain0 = None
        self.t_first = None
        self._hold = []               # [(t, x)]
        self.acc = {}                 # key -> {nperseg: HdrWelch}
        self._last = {}               # key -> last sample time fed [s]
        self.fs = None
        self.names = None
        self.n_noise_samples = {}     # key -> samples that were noise-only

    # ------------------------------------------------------------------ events
    def initial(self, law=None, gain_state=None):
        """Law and gain state before the first switch (from the declared parameters)."""
        if law and self.law0 is None:
            self.law0 = str(law)
        if gain_state and self.gain0 is None:
            self.gain0 = str(gain_state)

    def event(self, ev):
        """Take one event (``type``, ``t`` and its keys): exclusions and the regimes."""
        t = ev.get("t")
        if not isinstance(t, (int, float)) or not math.isfinite(t):
            return
        kind = ev.get("type")
        ex = self.cfg["exclude"]
        after = None
        if kind in ("kick", "trip", "watchdog"):
            after = float(ex["disturbance_s"])
        elif kind == "law_switch":
            ramp = ev.get("ramp_time_s")
            ramp = float(ramp) if isinstance(ramp, (int, float)) and math.isfinite(ramp) \
                else float(ex["gain_ramp_s"])
            after = 2.0 * ramp + float(ex["switch_s"])
            if isinstance(ev.get("from"), str) and not self._laws and self.law0 is None:
                self.law0 = ev["from"]
            if isinstance(ev.get("to"), str):
                bisect.insort(self._laws, (float(t), ev["to"]))
        elif kind == "gain_state":
            after = float(ex["gain_ramp_s"]) + float(ex["switch_s"])
            if isinstance(ev.get("from"), str) and not self._gains and self.gain0 is None:
                self.gain0 = ev["from"]
            if isinstance(ev.get("to"), str):
                bisect.insort(self._gains, (float(t), ev["to"]))
        elif kind == "state":
            after = float(ex["switch_s"])
        if after is not None:
            self.excl.append((float(t) - self.before, float(t) + after))

    def _timeline(self, items, first, t):
        if not items:
            return np.full(t.shape, first if first is not None else "unknown", dtype=object)
        times = np.array([a for a, _ in items])
        vals = np.array([first if first is not None else "unknown"] + [b for _, b in items],
                        dtype=object)
        return vals[np.searchsorted(times, t, side="right")]

    # ----------------------------------------------------------------- samples
    def feed(self, t, x, fs, names, state_at):
        """Add test-mass samples ``x`` (k, 6) at stamps ``t`` [s], stream rate ``fs``.

        ``state_at(t) -> array of state names`` gives the supervisor state per sample.
        """
        if fs is None or t.size == 0:
            return
        self.fs = float(fs)
        self.names = list(names)
        if self.t_first is None or t[0] < self.t_first:
            self.t_first = float(t.min())
        self._hold.append((t, x))
        t_now = float(t.max())
        self._commit(t_now - self.hold_s, state_at)

    def _commit(self, t_until, state_at):
        if not self._hold:
            return
        t = np.concatenate([a for a, _ in self._hold])
        x = np.concatenate([b for _, b in self._hold])
        order = np.argsort(t, kind="stable")
        t, x = t[order], x[order]
        k = int(np.searchsorted(t, t_until, side="right")) if math.isfinite(t_until) else t.size
        self._hold = [(t[k:], x[k:])] if k < t.size else []
        if k == 0:
            return
        t, x = t[:k], x[:k]
        ok = np.isfinite(x).all(axis=1)
        ok &= t >= self.t_first + float(self.cfg["exclude"]["start_s"])
        lo, hi = float(t[0]), float(t[-1])
        for a, b in self.excl:
            if b >= lo and a <= hi:
                ok &= ~((t >= a) & (t <= b))
        states = np.asarray(state_at(t), dtype=object)
        laws = self._timeline(self._laws, self.law0, t)
        gains = self._timeline(self._gains, self.gain0, t)
        off = np.isin(states, DISABLED_STATES)
        laws = np.where(off, "off", laws)
        gains = np.where(off, "-", gains)
        dt = 1.0 / self.fs
        # runs of one regime, all noise-only, without a gap (regimes change rarely: the
        # cuts are found elementwise, the keys built once per run)
        change = (states[1:] != states[:-1]) | (laws[1:] != laws[:-1]) | (gains[1:] != gains[:-1])
        cut = np.flatnonzero(change | (ok[1:] != ok[:-1]) | (np.diff(t) > 1.5 * dt)) + 1
        bounds = np.concatenate([[0], cut, [t.size]]).astype(int)
        for a, b in zip(bounds[:-1], bounds[1:]):
            if b <= a or not ok[a]:
                continue
            key = (states[a], laws[a], gains[a])
            accs = self.acc.get(key)
            if accs is None:
                accs = self.acc[key] = {}
                for s in self.lengths_s:
                    n = 2 ** int(math.floor(math.log2(max(s * self.fs, 1.0))))
                    if n >= 16 and n not in accs:
                        accs[n] = HdrWelch(self.fs, n, x.shape[1], orders=self.orders,
                                           overlap=self.overlap)
            last = self._last.get(key)
            if last is not None and not (0 < t[a] - last <= 1.5 * dt):
                for w in accs.values():
                    w.gap()
            for w in accs.values():
                w.feed(x[a:b])
            self._last[key] = float(t[b - 1])
            self.n_noise_samples[key] = self.n_noise_samples.get(key, 0) + (b - a)

    def finish(self, state_at):
        """Commit the held samples (call once, after the last sample).

        Samples committed before the first law switch or gain change was seen were
        labelled ``unknown``; the event's ``from`` names what ran then, so those regimes
        are renamed (and merged with a regime of that name).
        """
        self._commit(math.inf, state_at)
        for key in list(self.acc):
            state, law, gain = key
            new = (state, self.law0 if law == "unknown" and self.law0 else law,
                   self.gain0 if gain == "unknown" and self.gain0 else gain)
            if new == key:
                continue
            accs = self.acc.pop(key)
            n = self.n_noise_samples.pop(key, 0)
            self._last.pop(key, None)
            if new in self.acc:
                for length, w in accs.items():
                    if w.n_segments:
                        self.acc[new][length].merge(w)
            else:
                self.acc[new] = accs
            self.n_noise_samples[new] = self.n_noise_samples.get(new, 0) + n

    # ----------------------------------------------------------------- results
    def _choose(self, accs):
        """The accumulator to report: the longest segment with >= min_segments, else the
        longest with any."""
        ms = int(self.cfg["min_segments"])
        lens = sorted(accs, reverse=True)
        for n in lens:
            if accs[n].n_segments >= ms:
                return n
        for n in lens:
            if accs[n].n_segments > 0:
                return n
        return None

    def _result(self, accs):
        n = self._choose(accs)
        if n is None:
            return None
        return accs[n].result(resolve_factor=float(self.cfg["resolve_factor"]),
                              main_lobe_bins=int(self.cfg["main_lobe_bins"]))

    def regimes(self):
        """``{key: HdrSpectrum or None}`` per regime ``(state, law, gain_state)``."""
        return {k: self._result(a) for k, a in self.acc.items()}

    def merged(self, keys):
        """One spectrum from the segments of several regimes (same segment lengths)."""
        out = {}
        for k in keys:
            for n, w in self.acc[k].items():
                if w.n_segments == 0:
                    continue
                if n not in out:
                    out[n] = HdrWelch(w.fs, n, w.m, orders=w.orders, overlap=w.overlap)
                out[n].merge(w)
        return self._result(out) if out else None

    def per_state(self):
        """``{state: HdrSpectrum}`` (each state's regimes merged) and ``'all'``."""
        states = sorted({k[0] for k in self.acc})
        out = {s: self.merged([k for k in self.acc if k[0] == s]) for s in states}
        if self.acc:
            out["all"] = self.merged(list(self.acc))
        return out
