"""Transfer-function (FRF) estimation of the top-mass plant from excitation records.

What is estimated: the 6x6 sampled plant ``G(e^{j w T})`` from the total top-mass Euler
drive ``u`` (force along L, T, V [N], torque about R, P, Y [N m]; law plus excitation)
to the top-mass Euler OSEM signals ``y`` (L, T, V [m], R, P, Y [rad]). ``G[f, i, j]`` is
output ``i`` per input ``j``.

Periodic excitation (multisines on DFT bins, :func:`periodic_spectra` then
:func:`estimate_frf`): per measured period the DFT of ``u`` and ``y`` at the excited
lines, averaged over periods; ``G = Y U^-1`` from the averaged spectra. With the damping
loop closed this is still the open-loop plant: ``u`` and ``y`` are both measured and both
noisy (errors-in-variables), the noise is not periodic and averages out while the
excitation does not, so the estimate is consistent (Pintelon & Schoukens, *System
Identification*, 2nd ed., ch. 2 and 8). The uncertainty is measured, not assumed: the
sample covariance of ``[U; Y]`` across periods, propagated through ``Y U^-1`` to first
order.

Random or swept excitation (:func:`frf_welch`): the H1 estimate ``S_yu S_uu^-1`` with
Welch-averaged cross spectra and the multiple coherence per output. It is biased in
closed loop (the sensor noise reaches ``u`` through the law) and meant for open-loop
noise or sweep records.

Pure: numpy and scipy only (no rclpy).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.signal

from quad_msgs_tools.conventions import DOFS

__all__ = ["IdentError", "PeriodicSpectra", "Frf", "periodic_spectra", "estimate_frf",
           "frf_welch", "sampled_plant_frf", "bins_of_lines", "SCHEMA", "HANN_50_NEFF"]

#: ``schema`` field of :meth:`Frf.to_json` (docs/ident.md).
SCHEMA = "quad-ident-frf/1"
#: Variance-inflation factor of Welch averages with a Hann window at 50 % overlap: the
#: effective number of independent segments is K / (1 + 2 c^2), c = 0.167 the
#: correlation of adjacent overlapped segments (Welch 1967; Harris 1978, Table 1).
HANN_50_NEFF = 1.0 / (1.0 + 2.0 * 0.167 ** 2)
#: Relative bin tolerance when a line frequency [Hz] is mapped to a DFT bin: lines of a
#: periodic excitation are exactly k fs / N, so only the float print of the event differs.
_BIN_TOL = 1e-6


class IdentError(ValueError):
    """Bad input to the identification (one-line message saying what and where)."""


# --------------------------------------------------------------------- containers
@dataclass
class PeriodicSpectra:
    """Period-averaged spectra of one periodic record at its excited lines.

    Attributes
    ----------
    freqs_hz : numpy.ndarray, shape (nl,)
        Line frequencies ``k fs / N`` [Hz], ascending.
    bins : numpy.ndarray of int, shape (nl,)
        DFT bins ``k`` of the lines in one period of ``N`` samples.
    U, Y : numpy.ndarray of complex, shape (nl, 6)
        Mean over the measured periods of the DFT (scaled ``2/N``, so a sinusoid of
        amplitude ``a`` on a bin gives ``|U| = a``) of the input [N, N m] and output
        [m, rad].
    cov : numpy.ndarray of complex, shape (nl, 12, 12)
        Covariance of the *mean* ``[U; Y]`` (sample covariance across periods / periods).
    excited : numpy.ndarray of bool, shape (nl, 6)
        Which inputs the design excites at each line (not what the loop makes of it).
    periods : int
        Number of measured periods averaged (>= 2).
    period_samples : int
        ``N``.
    fs : float
        Sample rate [Hz].
    """

    freqs_hz: np.ndarray
    bins: np.ndarray
    U: np.ndarray
    Y: np.ndarray
    cov: np.ndarray
    excited: np.ndarray
    periods: int
    period_samples: int
    fs: float


def _nested(a):
    return np.asarray(a, dtype=float).tolist()


@dataclass
class Frf:
    """An estimated 6x6 frequency response with its uncertainty.

    Attributes
    ----------
    freqs_hz : numpy.ndarray, shape (nf,)
        Frequencies [Hz].
    G : numpy.ndarray of complex, shape (nf, 6, 6)
        ``G[f, i, j]``: output ``dofs[i]`` [m, rad] per input ``dofs[j]`` [N, N m].
    std : numpy.ndarray, shape (nf, 6, 6)
        Standard deviation of each complex element, ``sqrt(E|dG|^2)`` (same units as G).
    coherence : numpy.ndarray, shape (nf, 6)
        Per output: the multiple coherence (Welch) or, for periodic data, the fraction of
        one period's output power that is periodic (docs/ident.md); in [0, 1].
    dofs : tuple of str
        Input and output DOF order (``L, T, V, R, P, Y``).
    method : str
        ``'periodic'`` (Y U^-1 of period-averaged spectra) or ``'welch-h1'``.
    meta : dict
        JSON-ready provenance (sample rate, periods, grouping, bag, suspension ...).
    """

    freqs_hz: np.ndarray
    G: np.ndarray
    std: np.ndarray
    coherence: np.ndarray
    dofs: tuple = DOFS
    method: str = "periodic"
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        self.freqs_hz = np.asarray(self.freqs_hz, dtype=float)
        self.G = np.asarray(self.G, dtype=complex)
        self.std = np.asarray(self.std, dtype=float)
        self.coherence = np.asarray(self.coherence, dtype=float)
        self.dofs = tuple(self.dofs)
        nf, m = self.freqs_hz.size, len(self.dofs)
        for name, a, shape in (("G", self.G, (nf, m, m)), ("std", self.std, (nf, m, m)),
                               ("coherence", self.coherence, (nf, m))):
            if a.shape != shape:
                raise IdentError(f"Frf.{name} has shape {a.shape}, expected {shape}")

    def to_json(self):
        """The JSON-ready dict of docs/ident.md (schema :data:`SCHEMA`)."""
        return {"schema": SCHEMA, "method": self.method, "dofs": list(self.dofs),
                "units": {"input": "N (L, T, V), N m (R, P, Y)",
                          "output": "m (L, T, V), rad (R, P, Y)"},
                "index": "G[f][output][input]",
                "freqs_hz": _nested(self.freqs_hz),
                "G": {"re": _nested(self.G.real), "im": _nested(self.G.imag)},
                "std": _nested(self.std), "coherence": _nested(self.coherence),
                "meta": dict(self.meta)}

    @classmethod
    def from_json(cls, doc):
        """Inverse of :meth:`to_json` (a dict or a JSON string)."""
        if isinstance(doc, (str, bytes)):
            doc = json.loads(doc)
        if not isinstance(doc, dict) or doc.get("schema") != SCHEMA:
            raise IdentError(f"not a {SCHEMA} document")
        try:
            g = np.asarray(doc["G"]["re"], dtype=float) + 1j * np.asarray(doc["G"]["im"],
                                                                          dtype=float)
            return cls(doc["freqs_hz"], g, doc["std"], doc["coherence"], doc["dofs"],
                       doc.get("method", "periodic"), dict(doc.get("meta", {})))
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, IdentError):
                raise
            raise IdentError(f"bad {SCHEMA} document: {exc}") from None

    def save(self, path):
        """Write to ``path``: ``.npz`` (arrays plus the meta as JSON) or else JSON."""
        p = Path(path)
        if p.suffix == ".npz":
            np.savez(p, freqs_hz=self.freqs_hz, G=self.G, std=self.std,
                     coherence=self.coherence, dofs=np.array(self.dofs),
                     method=np.array(self.method), meta=np.array(json.dumps(self.meta)))
        else:
            p.write_text(json.dumps(self.to_json()) + "\n", encoding="utf-8")
        return p

    @classmethod
    def load(cls, path):
        """Read a file written by :meth:`save`."""
        p = Path(path)
        if p.suffix == ".npz":
            with np.load(p, allow_pickle=False) as z:
                return cls(z["freqs_hz"], z["G"], z["std"], z["coherence"],
                           tuple(str(d) for d in z["dofs"]), str(z["method"]),
                           json.loads(str(z["meta"])))
        return cls.from_json(p.read_text(encoding="utf-8"))


# ------------------------------------------------------------------ helpers
def _dof_index(d):
    if isinstance(d, (int, np.integer)) and 0 <= int(d) < 6:
        return int(d)
    if d in DOFS:
        return DOFS.index(d)
    raise IdentError(f"unknown DOF {d!r}; use one of {DOFS} or 0..5")


def _signals(u, y):
    u = np.asarray(u, dtype=float)
    y = np.asarray(y, dtype=float)
    if u.ndim != 2 or u.shape[1] != 6 or y.shape != u.shape:
        raise IdentError(f"u and y must both have shape (n, 6), got {u.shape} and {y.shape}")
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(y))):
        rows = np.flatnonzero(~(np.isfinite(u).all(1) & np.isfinite(y).all(1)))
        raise IdentError(f"non-finite samples in the record ({rows.size}, first at "
                         f"sample {rows[0]})")
    return u, y


def bins_of_lines(lines_hz, fs, period_samples):
    """DFT bins of line frequencies of a periodic excitation.

    Parameters
    ----------
    lines_hz : array_like, shape (k,)
        Frequencies [Hz]; each must be ``k fs / N`` for an integer ``k``.
    fs : float
        Sample rate [Hz].
    period_samples : int
        ``N``.

    Returns
    -------
    numpy.ndarray of int, shape (k,)

    Raises
    ------
    IdentError
        A frequency off the bin grid (by more than 1e-6 of a bin).
    """
    f = np.atleast_1d(np.asarray(lines_hz, dtype=float))
    x = f * period_samples / float(fs)
    k = np.rint(x).astype(int)
    bad = np.abs(x - k) > _BIN_TOL
    if np.any(bad):
        raise IdentError(f"line {f[bad][0]:.9g} Hz is not on the DFT grid of a "
                         f"{period_samples}-sample period at {fs:g} Hz (bin {x[bad][0]:.6f})")
    return k


# ----------------------------------------------------------- periodic spectra
def periodic_spectra(u, y, period_samples, start, periods, lines, fs=1.0, dofs=None):
    """Period-averaged DFT of input and output at the excited lines, with covariance.

    Parameters
    ----------
    u, y : array_like, shape (n, 6)
        Input (Euler drive [N, N m]) and output (Euler OSEM signals [m, rad]); sample
        ``k`` of ``y`` is read before ``u[k]`` is applied.
    period_samples : int
        ``N``, samples per excitation period.
    start : int
        First sample of the first *measured* period (after the settle periods).
    periods : int
        Measured periods (>= 2: the scatter across periods is the uncertainty).
    lines : dict or array_like of int
        ``{dof: bins}`` (dof a name ``'L'`` ... or index; the bins ``k`` that DOF is
        excited on), or a sequence of bins excited on the inputs ``dofs``.
    fs : float
        Sample rate [Hz] (only sets :attr:`PeriodicSpectra.freqs_hz`).
    dofs : sequence, optional
        Excited inputs when ``lines`` is a sequence (default all six).

    Returns
    -------
    PeriodicSpectra

    Raises
    ------
    IdentError
        Bad shapes, non-finite samples, too few samples or periods, bins off
        ``1 <= k < N/2``.
    """
    u, y = _signals(u, y)
    N, P, s0 = int(period_samples), int(periods), int(start)
    if N < 4 or P < 2 or s0 < 0:
        raise IdentError(f"need period_samples >= 4, periods >= 2 and start >= 0, got "
                         f"{period_samples}, {periods}, {start}")
    if s0 + P * N > u.shape[0]:
        raise IdentError(f"record too short: {P} periods of {N} from sample {s0} need "
                         f"{s0 + P * N} samples, have {u.shape[0]}")
    if isinstance(lines, dict):
        per = {_dof_index(d): np.atleast_1d(np.asarray(b, dtype=int)) for d, b in lines.items()}
    else:
        b = np.atleast_1d(np.asarray(lines, dtype=int))
        per = {_dof_index(d): b for d in (DOFS if dofs is None else dofs)}
    allb = np.unique(np.concatenate([b for b in per.values()] or [np.zeros(0, int)]))
    if allb.size == 0:
        raise IdentError("no excited lines")
    if allb[0] < 1 or 2 * allb[-1] >= N:
        raise IdentError(f"lines must be DFT bins 1 <= k < N/2 = {N / 2:g}, got "
                         f"{allb[0]} .. {allb[-1]}")
    excited = np.zeros((allb.size, 6), dtype=bool)
    for d, b in per.items():
        excited[np.searchsorted(allb, b), d] = True
    z = np.concatenate([u, y], axis=1)[s0:s0 + P * N].reshape(P, N, 12)
    Z = np.fft.rfft(z, axis=1)[:, allb, :] * (2.0 / N)           # (P, nl, 12)
    mean = Z.mean(axis=0)
    dev = Z - mean
    cov = np.einsum("pli,plj->lij", dev, dev.conj()) / ((P - 1) * P)
    return PeriodicSpectra(allb * float(fs) / N, allb, mean[:, :6], mean[:, 6:], cov,
                           excited, P, N, float(fs))


# ------------------------------------------------------------------- estimator
def _groups(freqs, excited, tol, order):
    """Split the frequency-sorted columns into estimation groups.

    A line whose own columns (stacked records) excite all six inputs is a group by
    itself (solved at that line). The other lines are taken in runs of adjacent lines
    until every input is excited on at least ``order + 1`` of them and there are
    ``6 (order + 1)`` columns (orthogonal / zippered designs). Returns a list of
    ``(column indices, spans lines)``; a last incomplete run is dropped.
    """
    groups, cur, count = [], [], np.zeros(6, dtype=int)
    i, n = 0, freqs.size
    while i < n:
        j = i
        while j + 1 < n and abs(freqs[j + 1] - freqs[i]) <= tol:
            j += 1
        cols = list(range(i, j + 1))        # a line goes whole into one group
        if excited[i:j + 1].any(axis=0).all() and (j + 1 - i) >= 6:
            groups.append((cols, False))
        else:
            cur.extend(cols)
            count += excited[i:j + 1].any(axis=0)
            if np.all(count >= order + 1) and len(cur) >= 6 * (order + 1):
                groups.append((cur, True))
                cur, count = [], np.zeros(6, dtype=int)
        i = j + 1
    return groups


def estimate_frf(experiments, order=2, rcond=1e-10):
    """``G = Y U^-1`` from period-averaged spectra of one or more records.

    Parameters
    ----------
    experiments : sequence of PeriodicSpectra
        Records at the same sample rate. Their (record, line) columns are sorted by
        frequency and grouped so that the designed excitation of each group covers all
        six inputs:

        * sequential records (one DOF each, same lines): each line is one group of the
          six records' columns, solved exactly at that line (no smoothness assumed);
        * an orthogonal (zippered) record (each DOF on its own interleaved lines): at
          each line only one input is excited, so ``G`` is solved over a run of
          adjacent lines, assuming it is a polynomial of degree ``order`` in frequency
          across the run (``6 (order + 1)`` lines; order 0: constant over 6 lines,
          order 1: linear over 12, order 2 (default): quadratic over 18, which removes
          the curvature bias of a ``1/f^2`` mass line -- on the quad at 14-30 Hz with
          1/16 Hz lines order 1 leaves a 4e-4 relative bias, order 2 2e-5). The estimate is the polynomial at the run's mean frequency.
          The assumption fails where ``G`` changes faster than the polynomial over the
          run, i.e. within a few half-power bandwidths ``f / Q`` of a lightly damped
          resonance of the *open-loop* plant (a closed loop does not help: the open-loop
          plant is what is estimated): there the bias exceeds the stated std, which is
          from noise only. Use sequential records, or a longer period (finer lines),
          to resolve them.

        More columns than parameters are solved in the least-squares sense.
    order : int
        Degree of the local polynomial of the adjacent-line groups (0 or more).
    rcond : float
        Groups whose regressor has a reciprocal condition number below this are dropped.

    Returns
    -------
    Frf
        ``method='periodic'``; ``std`` from the period-to-period covariance propagated to
        first order: ``dG = sum_m (dY_m - G dU_m) W[m, :6]`` with ``W`` the pseudo-inverse
        of the regressor, columns independent (different records or lines: DFT lines of
        stationary noise are uncorrelated to first order in 1/N).

    Raises
    ------
    IdentError
        No spectra, mixed sample rates, or no group with all six inputs excited.
    """
    exps = list(experiments)
    if not exps:
        raise IdentError("no periodic records to estimate from")
    order = int(order)
    if order < 0:
        raise IdentError(f"order must be >= 0, got {order}")
    fs = {float(e.fs) for e in exps}
    if len(fs) != 1:
        raise IdentError(f"records at different sample rates {sorted(fs)} Hz")
    fs = fs.pop()
    freqs = np.concatenate([e.freqs_hz for e in exps])
    U = np.concatenate([e.U for e in exps])
    Y = np.concatenate([e.Y for e in exps])
    C = np.concatenate([e.cov for e in exps])
    exc = np.concatenate([e.excited for e in exps])
    P = np.concatenate([np.full(e.freqs_hz.size, e.periods) for e in exps])
    order_ = np.argsort(freqs, kind="stable")
    freqs, U, Y, C, exc, P = (a[order_] for a in (freqs, U, Y, C, exc, P))
    # lines of different records on the same bin coincide to round-off
    tol = 1e-9 * fs
    out_f, out_g, out_s, out_c, sizes, spans = [], [], [], [], [], []
    for g, spanning in _groups(freqs, exc, tol, order):
        fc = freqs[g].mean()
        Ug, Yg = U[g].T, Y[g].T                               # (6, M)
        # regressor [U; d U; d^2 U ...], d the offset from fc scaled to the run's half
        # width (keeps the regressor well conditioned); a single line has d = 0
        npar = order + 1 if spanning else 1
        half = max(0.5 * np.ptp(freqs[g]), tol)
        d = (freqs[g] - fc) / half
        phi = np.concatenate([Ug * d ** p for p in range(npar)], axis=0)
        sv = np.linalg.svd(phi, compute_uv=False)
        if sv[-1] <= rcond * sv[0]:
            continue
        W = np.linalg.pinv(phi)                               # (M, 6 (order + 1))
        theta = Yg @ W
        G = theta[:, :6]
        # residual of each column to first order: dY_m - G(f_m) dU_m
        Gm = sum(theta[None, :, 6 * p:6 * p + 6] * d[:, None, None] ** p
                 for p in range(npar))                        # (M, 6, 6)
        J = np.concatenate([-Gm, np.broadcast_to(np.eye(6), Gm.shape)], axis=2)  # (M,6,12)
        ce = np.einsum("mia,mab,mib->mi", J, C[g], J.conj()).real   # diag of J C J^H
        var = np.einsum("mi,mj->ij", ce, np.abs(W[:, :6]) ** 2)
        # periodic power fraction of one period, per output (see Frf.coherence)
        v1 = np.real(np.diagonal(C[g], axis1=1, axis2=2))[:, 6:] * P[g][:, None]
        sig = np.maximum(np.abs(Y[g]) ** 2 - v1 / P[g][:, None], 0.0).sum(axis=0)
        noise = v1.sum(axis=0)
        tot = sig + noise
        coh = np.divide(sig, tot, out=np.zeros(6), where=tot > 0)
        out_f.append(fc)
        out_g.append(G)
        out_s.append(np.sqrt(np.maximum(var, 0.0)))
        out_c.append(coh)
        sizes.append(len(g))
        spans.append(float(np.ptp(freqs[g])))
    if not out_f:
        raise IdentError("no frequency where all six inputs are excited (need six "
                         "sequential records or an orthogonal multisine on all DOFs)")
    # 'line': every point solved at one line (records stacked); else adjacent lines
    grouping = "line" if max(spans) <= tol else "adjacent-lines"
    meta = {"fs_hz": fs, "records": len(exps), "periods": [int(e.periods) for e in exps],
            "period_samples": [int(e.period_samples) for e in exps],
            "grouping": grouping, "order": order if grouping != "line" else 0,
            "columns_per_point": [int(s) for s in sizes], "max_group_span_hz": max(spans)}
    return Frf(np.array(out_f), np.array(out_g), np.array(out_s), np.array(out_c),
               DOFS, "periodic", meta)


# ------------------------------------------------------------------------ Welch
def frf_welch(u, y, fs, nperseg, noverlap=None, window="hann", fmin_hz=0.0):
    """Nonparametric H1 estimate ``S_yu S_uu^-1`` from Welch-averaged cross spectra.

    Parameters
    ----------
    u, y : array_like, shape (n, 6)
        Input [N, N m] and output [m, rad].
    fs : float
        Sample rate [Hz].
    nperseg : int
        Segment length (resolution ``fs / nperseg``).
    noverlap : int, optional
        Default ``nperseg // 2``.
    window : str
        scipy window name.
    fmin_hz : float
        Frequencies below this (and DC) are left out [Hz].

    Returns
    -------
    Frf
        ``method='welch-h1'``; ``coherence[:, i]`` the multiple coherence of output ``i``
        with all six inputs; ``std[:, i, j]`` the first-order random error of the
        complex estimate, ``sqrt(S_yy,ii (1 - coh_i) [S_uu^-1]_jj / (n_eff - 6))``, with
        ``n_eff`` the segment count corrected for overlap (:data:`HANN_50_NEFF` for a
        Hann window at 50 %, else the count). Approximate: valid for many segments
        and input noise-free; biased in closed loop (module docstring).

    Raises
    ------
    IdentError
        Bad shapes, non-finite samples, or fewer than 7 effective segments.
    """
    u, y = _signals(u, y)
    nperseg = int(nperseg)
    noverlap = nperseg // 2 if noverlap is None else int(noverlap)
    n = u.shape[0]
    if nperseg < 8 or not 0 <= noverlap < nperseg or n < nperseg:
        raise IdentError(f"bad Welch segmentation: n={n}, nperseg={nperseg}, "
                         f"noverlap={noverlap}")
    k = 1 + (n - nperseg) // (nperseg - noverlap)
    neff = k * (HANN_50_NEFF if (window == "hann" and 2 * noverlap == nperseg) else 1.0)
    if neff <= 7:
        raise IdentError(f"only {neff:.1f} effective Welch segments; need > 7 for six inputs")
    opts = dict(fs=float(fs), window=window, nperseg=nperseg, noverlap=noverlap,
                detrend="constant", axis=-1)
    ut, yt = u.T, y.T
    # scipy's csd(x, y) = E[conj(X) Y]; S_ab[f, a, b] = E[A_a conj(B_b)] = csd(b, a)
    f, suu = scipy.signal.csd(ut[None, :, :], ut[:, None, :], **opts)   # [a, b] = E[U_a U_b*]
    _, syu = scipy.signal.csd(ut[None, :, :], yt[:, None, :], **opts)   # E[Y_i U_j*]
    _, syy = scipy.signal.welch(yt, **opts)
    keep = (f > 0) & (f >= fmin_hz)
    f = f[keep]
    suu = np.moveaxis(suu[..., keep], -1, 0)
    syu = np.moveaxis(syu[..., keep], -1, 0)
    syy = syy[:, keep].T
    suu_inv = np.linalg.inv(suu)
    G = syu @ suu_inv
    explained = np.einsum("fij,fjk,fik->fi", G, suu, G.conj()).real
    coh = np.clip(explained / syy, 0.0, 1.0)
    see = np.maximum(syy - explained, 0.0)
    diag_inv = np.real(np.diagonal(suu_inv, axis1=1, axis2=2))
    var = see[:, :, None] * diag_inv[:, None, :] / (neff - 6)
    meta = {"fs_hz": float(fs), "nperseg": nperseg, "noverlap": noverlap, "window": window,
            "segments": int(k), "effective_segments": float(neff)}
    return Frf(f, G, np.sqrt(var), coh, DOFS, "welch-h1", meta)


# ------------------------------------------------------------------------ model
def sampled_plant_frf(model, freqs_hz, fs, stage=None, chunk=256):
    """Exact zero-order-hold FRF of a model's stage, comparable with a measured one.

    The simulator (and the real loop) reads ``y[k]`` and then holds ``u[k]`` over
    ``[k, k+1)``; the sampled plant is the ZOH discretisation
    ``x[k+1] = A x[k] + B u[k]``, ``y[k] = C x[k] + D u[k]``, whose FRF at frequency
    ``f`` is ``C (z I - A)^-1 B + D`` at ``z = exp(j 2 pi f / fs)`` (it includes the
    sample of delay of the hold).

    Parameters
    ----------
    model : quad_plant_sim.model.SuspensionModel
        Needs ``discretize(fs, inputs, outputs)`` and ``stages``.
    freqs_hz : array_like, shape (nf,)
        Frequencies [Hz], below ``fs / 2``.
    fs : float
        Sample rate [Hz].
    stage : str, optional
        Stage whose Euler forces drive and whose displacements are read (default the
        top stage, where the OSEMs are).
    chunk : int
        Frequencies solved per batched call (bounds memory).

    Returns
    -------
    numpy.ndarray of complex, shape (nf, 6, 6)
        ``[f, output, input]``, L..Y [m/N, rad/(N m) ...].
    """
    stage = model.stages[0] if stage is None else stage
    names = [f"{stage}.{d}" for d in DOFS]
    disc = model.discretize(fs, inputs=names, outputs=names)
    f = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    z = np.exp(2j * np.pi * f / float(fs))
    nx = disc.A.shape[0]
    out = np.empty((f.size, 6, 6), dtype=complex)
    eye = np.eye(nx)
    for a in range(0, f.size, chunk):
        zz = z[a:a + chunk]
        m = zz[:, None, None] * eye - disc.A
        x = np.linalg.solve(m, np.broadcast_to(disc.B, (zz.size,) + disc.B.shape))
        out[a:a + chunk] = disc.C @ x + disc.D
    return out

