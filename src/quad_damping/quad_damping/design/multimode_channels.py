"""Channels of the multi-mode laws (paper Sec. VI): filter modules and their evaluation.

The building blocks of :mod:`quad_damping.design.multimode_study`:

* :func:`law_module`, :func:`lowpass_module`, :func:`velocity_module` -- the paper's
  damping law, the generic low-pass (its pole/zero pattern, scaled) and the velocity law
  as :class:`~quad_damping.control.filters.FilterModule`;
* ``_Channel`` -- the plant responses of one DOF on its symmetry-family plant, computed
  once, and the metrics and cost of a candidate ``(cascade, gain)`` on it: settling time,
  phase margin at the top unity-gain crossing, modulus margin (min |1 + L|) and the
  10 Hz noise against its Table I limit;
* :func:`evaluate_channel`, :func:`evaluate_mimo` -- a saved design checked on its SISO
  loop (partner loop of a coupled family closed as designed) and with all six loops of
  one law closed at once on the full model.
"""

import math

import numpy as np

from quad_msgs_tools.conventions import DOFS
from quad_plant_sim.model import build_quad_model
from quad_plant_sim.osem import load_osem_geometry

from quad_damping.design import analysis as an
from quad_damping.control import entry_cascade, load_design
from quad_damping.control.filters import FilterModule

__all__ = [
    "load_inputs", "law_module", "lowpass_module", "velocity_module", "evaluate_channel",
    "evaluate_mimo", "GENERIC_LP_VARIANT", "PARTNER", "FREQS",
]

FREQS = np.geomspace(0.02, 100.0, 700)

#: Designs key of yaw/interrupted with the generic optimised low-pass instead of the
#: paper's (not a registry law: a like-for-like comparison with the other three laws).
GENERIC_LP_VARIANT = "interrupted_generic_lowpass"

#: Partner loop inside a coupled family (L/P, T/R).
PARTNER = {"L": "P", "P": "L", "T": "R", "R": "T"}


def load_inputs(path=None):
    """The ``design_inputs`` section of the design file (dict)."""
    return load_design(path)["design_inputs"]


def _model(model):
    """``model``, or the nominal quad model if it is None."""
    return build_quad_model() if model is None else model


def law_module(inputs, law):
    """The paper's damping law as a unit-factor FilterModule (see filters docstring)."""
    spec = inputs["laws"][law]
    return FilterModule(zeros=spec.get("zeros", []), poles=spec.get("poles", []), gain=1.0,
                        gain_at_hz=None, name=law)


def _r(x, n=5):
    return float(f"{x:.{n}g}")


def lowpass_module(inputs, stages=3, alpha=1.0, beta=1.0, gamma=1.0):
    """Generic low-pass: the paper's pole/zero pattern, scaled.

    Parameters
    ----------
    stages : int
        Number of pole pairs (and zero pairs), 3..5.
    alpha, beta, gamma : float
        Pole-frequency, zero-frequency and pole-Q scale factors.

    Returns
    -------
    FilterModule
        Unit DC gain (``gain_at_hz=0``), roots rounded to 5 significant digits so that
        the saved design reproduces exactly.
    """
    lp = inputs["paper_lowpass"]
    poles = list(lp["poles"]) + list(lp.get("extra_poles", []))
    zeros = list(lp["zeros"]) + list(lp.get("extra_zeros", []))
    if not 1 <= stages <= len(poles):
        raise ValueError(f"stages must be 1..{len(poles)}, got {stages}")
    p = [[_r(f * alpha), _r(q * gamma)] for f, q in poles[:stages]]
    z = [[_r(f * beta), _r(q)] for f, q in zeros[:stages]]
    return FilterModule(zeros=z, poles=p, gain=1.0, gain_at_hz=0.0, name="lowpass")


def velocity_module(inputs):
    """Velocity law ``s / (1 + s / w_p)`` (unit-factor gain: ``gain`` = damping coefficient)."""
    return FilterModule(zeros=[0.0], poles=[float(inputs["velocity"]["pole_hz"])], gain=1.0,
                        gain_at_hz=None, name="velocity")


# --------------------------------------------------------------------- channel evaluator

class _Channel:
    """Precomputed plant responses of one DOF for fast evaluation of candidate filters."""

    def __init__(self, model, dof, inputs, noise_asd_10, closed=None):
        self.dof = dof
        self.plant = an.dof_plant(model, dof, reduce="family", closed=closed)
        self.P = self.plant.freqresp(FREQS)
        fn = float(inputs["targets"]["noise_frequency_hz"])
        self.fn = fn
        self.P10 = self.plant.freqresp([fn])[:, 0]
        self.noise = float(noise_asd_10)
        self.limit = float(inputs["targets"]["noise_limits"][dof])
        self.margin = float(inputs["targets"].get("noise_margin", 1.0))
        self.pm_target = float(inputs["targets"]["phase_margin_deg"])
        self.level = float(inputs["targets"]["settle_level"])
        o = inputs["optimiser"]
        self.t = np.arange(0.0, float(o["t_end_s"]) + 1e-9, float(o["dt_s"]))
        self.pm_w = float(o["pm_weight"])
        self.noise_w = float(o["noise_weight"])
        # modulus margin: the loop's closest approach to -1 over the whole band, so that
        # every crossing (not only the top one) keeps its margin
        self.mm_target = float(o.get("modulus_margin", 0.0))
        self.mm_w = float(o.get("mm_weight", 0.0))
        self.delay = float(inputs["targets"].get("loop_delay_s", 0.0))
        self._delay_f = np.exp(-2j * np.pi * FREQS * self.delay)
        self._delay_10 = np.exp(-2j * np.pi * self.fn * self.delay)

    def evaluate(self, cascade, gain, full=True):
        """Metrics of the SISO closed loop (dict).

        ``full=False`` (inside the optimiser's search) skips the check that the loop is
        also stable without the delay; every recorded design is evaluated in full.
        """
        K = cascade.freqresp(FREQS) * self._delay_f
        L = gain * K * self.P[0]
        mg = an.loop_margins(FREQS, L)
        mm = float(np.min(np.abs(1.0 + L)))
        K10 = cascade.freqresp([self.fn])[0] * self._delay_10
        T10 = abs(self.P10[1] * gain * K10 / (1.0 + gain * K10 * self.P10[0]))
        out = {"phase_margin_deg": mg["phase_margin_deg"], "top_ugf_hz": mg["top_ugf_hz"],
               "gain_margin_db": mg["gain_margin_db"], "modulus_margin": mm,
               "noise_at_10hz": T10 * self.noise,
               "noise_limit_at_10hz": self.limit}
        kss = cascade.state_space()     # once, for both loops below
        cl = an.siso_closed_loop(self.plant, kss, gain, self.delay)
        p = cl.modal()[0]               # the eigenvectors are needed for the envelope
        mr = float(np.max(p.real))
        if self.delay > 0 and full and mr < 0:
            # stable with and without the delay: a design must not depend on the lag
            p0 = an.siso_closed_loop(self.plant, kss, gain).poles()
            mr = max(mr, float(np.max(p0.real)))
        out["max_real_pole"] = mr
        if mr >= 0:
            out.update(stable=False, settling_time_s=math.inf, decay_time_s=math.inf)
            return out
        ts, tau, _ = an.envelope_metrics(cl, 1, 0, self.t, self.level)
        out["stable"] = True
        out["settling_time_s"] = ts
        out["decay_time_s"] = tau
        return out

    def noise_limited_gain(self, cascade):
        """Gain at which the 10 Hz noise reaches the limit x margin (open-loop estimate)."""
        K10 = abs(cascade.freqresp([self.fn])[0])
        per_gain = abs(self.P10[1]) * K10 * self.noise
        return self.limit * self.margin / per_gain if per_gain > 0 else math.inf

    def cost(self, met):
        if not met["stable"]:
            return 1e4 * (1.0 + met["max_real_pole"])
        ts = met["settling_time_s"]
        if not math.isfinite(ts):
            ts = self.t[-1] + min(met["decay_time_s"], 1e4)
        pen = 1.0
        pm = met["phase_margin_deg"]
        if pm is not None and pm < self.pm_target:
            pen += self.pm_w * (self.pm_target - pm) ** 2
        mm = met.get("modulus_margin")
        if self.mm_target > 0 and mm is not None and mm < self.mm_target:
            pen += self.mm_w * ((self.mm_target - mm) / self.mm_target) ** 2
        ratio = met["noise_at_10hz"] / (self.limit * self.margin)
        if ratio > 1.0:
            pen += self.noise_w * math.log10(ratio) ** 2 * 10.0
        return ts * pen


def _clean(d):
    out = {}
    for k, v in d.items():
        if isinstance(v, (float, np.floating)):
            v = float(v)
            out[k] = _r(v, 6) if math.isfinite(v) else (None if math.isnan(v) else float(v))
        elif isinstance(v, (bool, np.bool_)):
            out[k] = bool(v)
        elif isinstance(v, list):
            out[k] = [float(x) for x in v]
        else:
            out[k] = v
    return out


def _closed_dict(dof, design):
    if design is None:
        return None
    return {dof: entry_cascade(design)}


# ------------------------------------------------------------------------- MIMO evaluation

def evaluate_mimo(model, law_designs, geometry=None, inputs=None, t_end=300.0, dt=0.05):
    """All six channels of one law closed at once on the full model.

    Parameters
    ----------
    model : SuspensionModel
    law_designs : dict
        ``{dof: design}`` (the ``designs[law]`` mapping of the design file).
    geometry : OsemGeometry, optional (default the nominal one)

    Returns
    -------
    dict
        ``stable``, ``max_real_pole``, and per DOF ``settling_time_s``,
        ``decay_time_s``, ``noise_at_10hz`` (with the Euler sensor noise of the
        nominal sensing matrix).
    """
    inputs = inputs or load_inputs()
    if geometry is None:
        geometry = load_osem_geometry()
    chans = {}
    for d in DOFS:
        e = law_designs.get(d)
        if e:
            chans[d] = entry_cascade(e)
    cl = an.mimo_closed_loop(model, chans, geometry=geometry,
                             delay_s=float(inputs["targets"].get("loop_delay_s", 0.0)))
    st, mr = an.stability(cl)
    # also without the delay (the continuous model as other studies use it)
    st0, mr0 = an.stability(an.mimo_closed_loop(model, chans, geometry=geometry))
    st, mr = st and st0, max(mr, mr0)
    fn = float(inputs["targets"]["noise_frequency_hz"])
    noise = an.euler_sensor_noise_asd([fn], sensing=geometry.sensing_matrix())[:, 0]
    out = {"stable": st, "max_real_pole": mr, "dofs": {}}
    L3 = model.stages[-1]
    for i, d in enumerate(DOFS):
        if d not in chans:
            continue
        io = cl.output_names.index(f"{L3}.{d}")
        met = an.impulse_metrics(cl, io, i, t_end=t_end, dt=dt,
                                 level=float(inputs["targets"]["settle_level"]))
        T10 = abs(cl.freqresp([fn], io, i)[0])
        out["dofs"][d] = _clean({"settling_time_s": met["settling_time_s"],
                                 "decay_time_s": met["decay_time_s"],
                                 "noise_at_10hz": T10 * noise[i],
                                 "noise_limit_at_10hz": float(inputs["targets"]["noise_limits"][d])})
    return out


def _inner_closed(designs_law, dof):
    """The partner loop of ``dof`` (L/P, T/R) closed with its design, as designed."""
    e = PARTNER.get(dof)
    return _closed_dict(e, designs_law.get(e)) if e is not None else None


def evaluate_channel(model, law, dof, design=None, inputs=None, sensing=None):
    """SISO metrics of a saved design (family plant, inner loop closed as designed);
    ``sensing``: the OSEM -> Euler matrix of the sensor noise (default the quad's)."""
    model = _model(model)
    d = load_design(design)
    inputs = inputs or d["design_inputs"]
    e = d["designs"][law][dof]
    fn = float(inputs["targets"]["noise_frequency_hz"])
    ch = _Channel(model, dof, inputs,
                  an.euler_sensor_noise_asd([fn], sensing=sensing)[DOFS.index(dof), 0],
                  closed=_inner_closed(d["designs"][law], dof))
    return _clean(ch.evaluate(*entry_cascade(e)))
