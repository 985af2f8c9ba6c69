"""Measurement campaigns: how long to excite, on which lines, and the offline run.

A campaign is a list of *records*, each one excitation of the damping node (its
``excitation_*`` parameters, docs/nodes.md). :func:`plan_campaign` chooses them from the
suspension and the law that damps it while it is measured:

* **Resolution.** The multisine's lines are ``k / T_p``. Two damped modes closer than
  ``df_min`` must have at least :data:`LINES_PER_GAP` lines between them so that the
  fit sees each one's own resonance-antiresonance shape: ``T_p >= LINES_PER_GAP /
  df_min``, rounded up to a power-of-two number of samples (the aLIGO quad's closest
  pair, 2.986 and 3.013 Hz, gives 55.5 s, so 64 s at 256 Hz).
* **Ringdown.** Each record starts with settle periods that are not measured: the
  transient of switching the excitation on must decay below ``transient_level`` of its
  start after the ramp, ``T_settle >= ramp + tau_max ln(1 / transient_level)``, with ``tau_max`` the slowest
  1/e time of the damped modes in the *sampled* closed loop of the measuring law on the
  model (the velocity law on the quad: 9.0 s, so 4 + 56 s: one 64 s period; the multi-mode laws
  leave a 0.44 Hz mode at 55-75 s, which is why they are not the measuring law).
* **Averaging.** ``periods`` measured periods (>= 2, so that the scatter between them
  gives each line's uncertainty).

``sequential`` campaigns excite one DOF per record (six records, the full 6x6 FRF per
line); ``orthogonal`` campaigns excite all DOFs at once on interleaved lines in one
record (settled once; each DOF's own lines are six times sparser, so ``T_p`` is six
times longer for the same per-DOF resolution).

:func:`run_offline` runs a plan against a :class:`~quad_plant_sim.simulator.PlantSimulator`
with the same excitation generator the damping node uses, the law in the loop, and the
drive limited as the node's guard limits it; the result is what a bag of the same
campaign holds (Euler drive and OSEM signals plus each record's metadata).

Pure (no rclpy).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from quad_msgs_tools.conventions import DOFS

__all__ = ["CampaignPlan", "plan_campaign", "run_offline", "slowest_decay_s", "closest_gap_hz",
           "LINES_PER_GAP", "TRANSIENT_LEVEL", "RAMP_S", "spec_of", "frf_from_records", "MEASURING_LAW", "DEFAULT_BAND_HZ"]

#: Lines between the two closest damped modes (design choice: 1.5 puts at least one
#: line strictly between any two modes, so no two resonances share a line's neighbours).
LINES_PER_GAP = 1.5
#: Transient left at the first measured period, relative to its start (design choice:
#: 2e-3 is below the period-to-period scatter of a 1 % uncertainty per line, and with the
#: velocity law's 9 s it keeps the quad's settling inside one 64 s period).
TRANSIENT_LEVEL = 2e-3
#: Cosine ramp of the excitation on and off [s] (design choice: longer than a period of
#: the lowest mode, 3 s on the quad, so that switching on kicks nothing above it).
RAMP_S = 4.0
#: The law that damps the suspension while it is measured: its slowest damped mode has
#: 1/e ~ 9 s on the nominal quad and on perturbed ones (the multi-mode laws leave
#: 55-75 s, the modal law may be unstable on the real plant: what is being cured).
MEASURING_LAW = "velocity"
#: Default excitation band [Hz]: below the lowest mode (0.33 Hz on the quad) to above the
#: damped ones; the fit uses what the lines see.
DEFAULT_BAND_HZ = (0.1, 10.0)


def slowest_decay_s(suspension, law):
    """Slowest 1/e time [s] of the damped modes in the sampled closed loop of ``law``.

    Parameters
    ----------
    suspension : quad_plant_sim.suspension.Suspension
    law : built law (``fs`` attribute; :func:`quad_damping.control.registry.make_controller`)

    Returns
    -------
    float
        ``inf`` if the loop is unstable.
    """
    from quad_damping.design import lawss
    z = lawss.sampled_closed_loop_poles(suspension.model, suspension.geometry, law)
    z = z[np.abs(z) > 1e-12]          # the laws' pure delays sit at z = 0
    if np.max(np.abs(z)) >= 1.0 + 1e-12:
        return math.inf
    s = np.log(z) * law.fs
    f = np.abs(s.imag) / (2 * np.pi)
    cut = suspension.damped_below_hz
    sel = (f > 0) & (f < (cut if cut is not None else np.inf))
    return float(np.max(-1.0 / s.real[sel]))


def closest_gap_hz(suspension):
    """Smallest spacing [Hz] between two damped modes of the suspension's model."""
    f = np.sort(np.asarray(suspension.model.frequencies_hz(), dtype=float))
    f = f[:suspension.damped_modes(f)]
    return float(np.min(np.diff(f))) if f.size > 1 else math.inf


@dataclass
class CampaignPlan:
    """A planned measurement campaign.

    Attributes
    ----------
    fs : float
        Sample rate [Hz].
    law : str
        The law that damps the suspension during the measurement.
    records : list of dict
        The damping node's excitation parameters of each record, in order.
    period_s, settle_periods, periods : float, int, int
    duration_s : float
        Excited time of the whole campaign [s] (records back to back).
    reasoning : dict
        The numbers the plan was made from (``tau_max_s``, ``gap_hz``, ...).
    """

    fs: float
    law: str
    records: list
    period_s: float
    settle_periods: int
    periods: int
    duration_s: float
    reasoning: dict = field(default_factory=dict)

    def to_json(self):
        """JSON-ready dict."""
        return {"fs": self.fs, "law": self.law, "records": self.records,
                "period_s": self.period_s, "settle_periods": self.settle_periods,
                "periods": self.periods, "duration_s": self.duration_s,
                "reasoning": self.reasoning}


def _pow2_at_least(n):
    return 1 << int(math.ceil(math.log2(max(1.0, n))))


def plan_campaign(suspension, fs=256.0, law=MEASURING_LAW, mode="sequential", periods=3,
                  band_hz=DEFAULT_BAND_HZ, amplitude=1.0, period_s=None, dofs=DOFS,
                  max_duration_s=1800.0, seed=0, ramp_s=RAMP_S, lines_per_gap=LINES_PER_GAP,
                  transient_level=TRANSIENT_LEVEL, budget_fraction=0.5):
    """Plan a campaign for ``suspension`` (see the module notes for the rules).

    Parameters
    ----------
    suspension : Suspension or str
    fs : float
        Sample rate [Hz].
    law : str
        Measuring law (a registry name; its sampled loop on the model sets the settling).
    mode : {'sequential', 'orthogonal'}
    periods : int
        Measured periods per record (>= 2).
    band_hz : (float, float)
    amplitude : float
        Requested rms per excited DOF [N, N m]; the node caps it to its drive budget.
    period_s : float, optional
        Override the resolution rule [s].
    dofs : sequence of str
    max_duration_s : float
        Longest campaign accepted [s].
    seed : int
        First record's phase seed (record ``i`` uses ``seed + i``).
    ramp_s : float
        Ramp on and off [s] (inside the first settle period).

    Returns
    -------
    CampaignPlan

    Raises
    ------
    ValueError
        Unknown mode, too few periods, an unstable measuring loop, or a plan longer
        than ``max_duration_s`` (the message says what would fit).
    """
    from quad_plant_sim import suspension as qsus
    from quad_damping.control.registry import make_controller
    sus = qsus.load(suspension) if not isinstance(suspension, qsus.Suspension) else suspension
    fs = float(fs)
    if mode not in ("sequential", "orthogonal"):
        raise ValueError(f"mode must be 'sequential' or 'orthogonal', got {mode!r}")
    if int(periods) < 2:
        raise ValueError(f"periods must be >= 2 (their scatter is the uncertainty), got {periods}")
    dofs = tuple(dofs)
    bad = [d for d in dofs if d not in DOFS]
    if bad or not dofs:
        raise ValueError(f"dofs must be a non-empty subset of {DOFS}, got {list(dofs)}")
    kwargs = {}
    if not sus.is_default:
        from quad_damping.control.stack import NodeLawStack
        ctrl = NodeLawStack(fs, suspension=str(sus.path)).build(law)
    else:
        ctrl = make_controller(law, fs, **kwargs)
    tau = slowest_decay_s(sus, ctrl)
    if not math.isfinite(tau):
        raise ValueError(f"the measuring law {law!r} is unstable on {sus.name}'s model")
    gap = closest_gap_hz(sus)
    settle_s = tau * math.log(1.0 / transient_level)
    n_zip = len(dofs) if mode == "orthogonal" else 1
    if period_s is None:
        need = lines_per_gap / gap * n_zip if math.isfinite(gap) else 16.0
        n_per = _pow2_at_least(need * fs)
    else:
        p_s = float(period_s)
        if not (math.isfinite(p_s) and round(p_s * fs) >= 1):
            raise ValueError(f"period_s must be a finite number of at least one sample "
                             f"(1/fs = {1.0 / fs:g} s), got {period_s!r}")
        n_per = int(round(p_s * fs))
    T = n_per / fs
    ramp = float(ramp_s)
    if not (math.isfinite(ramp) and ramp >= 0):
        raise ValueError(f"ramp_s must be a finite number >= 0, got {ramp_s!r}")
    settle = max(1, int(math.ceil((settle_s + ramp) / T)))
    n_rec = len(dofs) if mode == "sequential" else 1
    duration = n_rec * (settle + int(periods)) * T
    if duration > max_duration_s:
        raise ValueError(
            f"campaign of {duration:.0f} s ({n_rec} record(s) x ({settle} settle + {periods} "
            f"measured) x {T:g} s) is longer than max_duration_s={max_duration_s:g}; use fewer "
            "periods, a shorter period_s or fewer dofs")
    base = {"excitation": "multisine", "excitation_band_hz": [float(band_hz[0]), float(band_hz[1])],
            "excitation_amplitude": float(amplitude), "excitation_period_s": T,
            "excitation_periods": int(periods), "excitation_settle_periods": settle,
            "excitation_ramp_s": ramp, "excitation_budget_fraction": float(budget_fraction)}
    if mode == "sequential":
        records = [dict(base, excitation_dofs=d, excitation_seed=int(seed) + i,
                        excitation_orthogonal=False) for i, d in enumerate(dofs)]
    else:
        records = [dict(base, excitation_dofs=",".join(dofs), excitation_seed=int(seed),
                        excitation_orthogonal=True)]
    # what the damping node refuses, refused here (its _check_excitation: the spec at fs
    # and the budget fraction in (0, 1))
    if not (math.isfinite(float(budget_fraction)) and 0 < float(budget_fraction) < 1):
        raise ValueError(f"budget_fraction must be a number in (0, 1), got {budget_fraction!r}")
    for rec in records:
        reason = spec_of(rec).check(fs)
        if reason:
            raise ValueError(f"the damping node would refuse record {rec['excitation_dofs']}: {reason}")
    reasoning = {"tau_max_s": tau, "settle_s": settle_s, "gap_hz": gap,
                 "lines_per_gap": lines_per_gap, "transient_level": transient_level,
                 "resolution_hz": 1.0 / T, "per_dof_resolution_hz": n_zip / T,
                 "rule": (f"T_p = 2^ceil(log2({lines_per_gap} / df_min x fs{' x n_dofs' if n_zip > 1 else ''}))"
                          f" samples; settle = ceil((ramp + tau_max ln(1/{transient_level:g})) / T_p) periods")}
    return CampaignPlan(fs=fs, law=law, records=records, period_s=T, settle_periods=settle,
                        periods=int(periods), duration_s=duration, reasoning=reasoning)


def spec_of(record):
    """The :class:`~quad_damping.control.excitation.ExcitationSpec` of one record's node
    parameters (``excitation`` is the kind; ``excitation_budget_fraction`` is the
    node's, not the signal's)."""
    from quad_damping.control.excitation import ExcitationSpec
    d = {}
    for k, v in record.items():
        if k == "excitation":
            d["kind"] = v
        elif k == "excitation_dofs":
            d["dofs"] = tuple(x.strip() for x in str(v).split(",") if x.strip())
        elif k == "excitation_band_hz":
            d["band_hz"] = tuple(float(f) for f in v)
        elif k != "excitation_budget_fraction" and k.startswith("excitation_"):
            d[k[len("excitation_"):]] = v
    return ExcitationSpec.from_params(d)


def run_offline(plan, plant, law, actuation, sensing, coil_to_wrench, output_limit_n=0.1):
    """Run a campaign on a simulated plant, records back to back, the law in the loop.

    Parameters
    ----------
    plan : CampaignPlan
    plant : PlantSimulator
        The (true) plant, already built with its noise; it is not reset.
    law : object
        ``step(y_osem) -> coil forces`` (the measuring law).
    actuation : ndarray (6, 6)
        The node's Euler -> coil matrix (the excitation is mapped through it).
    sensing : ndarray (6, 6)
        OSEM -> Euler matrix used to express the recorded OSEM signals.
    coil_to_wrench : ndarray (6, 6)
        Coil -> Euler wrench (``T.T``) of the recorded drive.
    output_limit_n : float
        The guard's coil limit [N] (the total drive is clipped to it, as in the node).

    Returns
    -------
    list of dict
        Per record: ``u`` (n, 6) Euler drive [N, N m], ``y`` (n, 6) Euler OSEM signals
        [m, rad], ``meta`` (the generator's metadata), ``params`` (the record's node
        parameters), ``clipped`` (samples where the limit acted).
    """
    from quad_damping.control.excitation import ExcitationGenerator
    out = []
    A = np.asarray(actuation, dtype=float)
    for rec in plan.records:
        gen = ExcitationGenerator(spec_of(rec), plan.fs, actuation=A,
                                  coil_budget_n=rec["excitation_budget_fraction"] * output_limit_n)
        n = gen.n_total
        exc = gen.block(n) @ A.T        # the record does not depend on the loop
        U = np.empty((n, 6))
        Y = np.empty((n, 6))
        clipped = 0
        for j in range(n):
            y, _ = plant.output()
            u = np.asarray(law.step(y), dtype=float) + exc[j]
            lim = np.abs(u) > output_limit_n
            if lim.any():
                clipped += 1
                u = np.clip(u, -output_limit_n, output_limit_n)
            plant.step(u)
            U[j] = u
            Y[j] = y
        out.append({"u": U @ np.asarray(coil_to_wrench).T, "y": Y @ np.asarray(sensing).T,
                    "meta": gen.metadata(), "params": dict(rec), "clipped": clipped})
    return out


def frf_from_records(records, fs, order=2):
    """The FRF of :func:`run_offline`'s records, by the estimator a bag goes through
    (:func:`quad_damping.ident.frf.periodic_spectra` per record on the generator's
    exact bins, then :func:`~quad_damping.ident.frf.estimate_frf`).

    Returns
    -------
    quad_damping.ident.frf.Frf
    """
    from quad_damping.ident.frf import estimate_frf, periodic_spectra
    spectra = []
    for r in records:
        m = r["meta"]
        N = int(m["period_samples"])
        lines = {d: np.asarray(b, dtype=int) for d, b in m["lines_bins"].items()}
        spectra.append(periodic_spectra(r["u"], r["y"], N, int(m["settle_periods"]) * N,
                                        int(m["periods"]), lines, fs=float(fs)))
    return estimate_frf(spectra, order=order)
