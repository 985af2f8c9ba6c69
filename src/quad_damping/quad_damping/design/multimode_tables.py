"""Table II of the multi-mode study (paper Sec. VI): the four laws per DOF, against the paper.

:func:`multimode_report` evaluates saved (or given) designs: SISO metrics on the
family plant, settling, decay and 10 Hz noise with all six loops of a law closed
(:func:`quad_damping.design.multimode_channels.evaluate_mimo`), the yaw/interrupted
variant with the generic low-pass, and the comparison with the paper's numbers.
"""

import math

import numpy as np

from quad_msgs_tools.conventions import DOFS

from quad_damping.design import analysis as an
from quad_damping.design.multimode_channels import (
    GENERIC_LP_VARIANT, _Channel, _clean, _inner_closed, _model, _r, evaluate_channel,
    evaluate_mimo)
from quad_damping.control import MULTIMODE_LAWS, entry_cascade, load_design

__all__ = ["multimode_report"]


def multimode_report(dofs, designs=None, model=None, inputs=None, mimo=True, geometry=None):
    """Table II style results for the given DOFs from saved (or given) designs.

    ``model`` and ``geometry`` (its OSEM layout) default to the nominal quad's.

    Returns
    -------
    dict or list of dict
        Per DOF ``{"dof", "laws": {law: {settling_time_s, decay_time_s,
        phase_margin_deg, noise_at_10hz, noise_limit_at_10hz, ...}}, "paper",
        "difference"}``. Settling/decay come from the MIMO closed loop with all six
        channels of that law closed (``siso_*`` keep the single-channel values).
    """
    model = _model(model)
    d = load_design(designs)
    inputs = inputs or d["design_inputs"]
    des = d["designs"]
    missing = [law for law in MULTIMODE_LAWS if law not in des]
    if missing:
        raise ValueError(f"design file has no designs for {missing}; run `quad-design multimode --dof all --write`")
    sensing = None if geometry is None else geometry.sensing_matrix()
    mim = ({law: evaluate_mimo(model, des[law], geometry=geometry, inputs=inputs)
            for law in MULTIMODE_LAWS} if mimo else {})
    reports = []
    for dof in dofs:
        laws = {}
        for law in MULTIMODE_LAWS:
            siso = evaluate_channel(model, law, dof, d, inputs, sensing=sensing)
            entry = {"settling_time_s": siso["settling_time_s"], "decay_time_s": siso["decay_time_s"],
                     "phase_margin_deg": siso["phase_margin_deg"],
                     "modulus_margin": siso.get("modulus_margin"),
                     "noise_at_10hz": siso["noise_at_10hz"],
                     "noise_limit_at_10hz": siso["noise_limit_at_10hz"],
                     "top_ugf_hz": siso["top_ugf_hz"], "gain": des[law][dof]["gain"]}
            if mimo:
                m = mim[law]["dofs"][dof]
                entry.update({"siso_settling_time_s": entry["settling_time_s"],
                              "siso_decay_time_s": entry["decay_time_s"],
                              "siso_noise_at_10hz": entry["noise_at_10hz"],
                              "settling_time_s": m["settling_time_s"],
                              "decay_time_s": m["decay_time_s"],
                              "noise_at_10hz": m["noise_at_10hz"],
                              "mimo_stable": mim[law]["stable"]})
            entry["meets_noise_limit"] = bool(entry["noise_at_10hz"] is not None
                                              and entry["noise_at_10hz"] <= entry["noise_limit_at_10hz"])
            laws[law] = entry
        rep = {"dof": dof, "laws": laws}
        rep.update(_paper_comparison(dof, laws, inputs))
        var = des.get(GENERIC_LP_VARIANT, {}).get(dof)
        if var is not None:
            rep[GENERIC_LP_VARIANT] = _variant_entry(model, dof, var, des, inputs, laws, mimo,
                                                     geometry)
            rep["difference"] += "; " + rep[GENERIC_LP_VARIANT]["note"]
        reports.append(rep)
    return reports


def _variant_entry(model, dof, var, des, inputs, laws, mimo, geometry=None):
    """Metrics of the interrupted law with the generic low-pass, and how it ranks."""
    fn = float(inputs["targets"]["noise_frequency_hz"])
    sensing = None if geometry is None else geometry.sensing_matrix()
    ch = _Channel(model, dof, inputs,
                  an.euler_sensor_noise_asd([fn], sensing=sensing)[DOFS.index(dof), 0],
                  closed=_inner_closed(des["interrupted"], dof))
    siso = _clean(ch.evaluate(*entry_cascade(var)))
    e = {k: siso[k] for k in ("settling_time_s", "decay_time_s", "phase_margin_deg",
                              "modulus_margin", "noise_at_10hz", "noise_limit_at_10hz")}
    e["gain"] = var["gain"]
    if mimo:
        m = evaluate_mimo(model, dict(des["interrupted"], **{dof: var}), inputs=inputs,
                          geometry=geometry)
        e.update(siso_settling_time_s=e["settling_time_s"], siso_decay_time_s=e["decay_time_s"],
                 settling_time_s=m["dofs"][dof]["settling_time_s"],
                 decay_time_s=m["dofs"][dof]["decay_time_s"],
                 noise_at_10hz=m["dofs"][dof]["noise_at_10hz"], mimo_stable=m["stable"])
    others = [laws[k]["settling_time_s"] for k in ("simple", "truncated", "resonant")]
    if all(x is not None and math.isfinite(x) for x in others) and math.isfinite(e["settling_time_s"]):
        mean = float(np.mean(others))
        pct = 100.0 * (1.0 - e["settling_time_s"] / mean)
        e["quicker_than_mean_of_others_pct"] = _r(pct, 4)
        e["note"] = (f"with the generic optimised low-pass (as the other three laws have) the "
                     f"interrupted law settles in {e['settling_time_s']:.1f} s (1/e "
                     f"{e['decay_time_s']:.1f} s), {abs(pct):.0f} % "
                     f"{'quicker' if pct >= 0 else 'slower'} than the mean of the "
                     f"others ({mean:.1f} s; paper 15 % quicker)")
    else:
        e["note"] = "interrupted law with the generic low-pass: no finite settling time"
    return e


def _paper_comparison(dof, laws, inputs):
    paper = inputs["paper"]
    ts = {k: v["settling_time_s"] for k, v in laws.items()}
    fin = {k: v for k, v in ts.items() if v is not None and math.isfinite(v)}
    notes = []
    if len(fin) == 4:
        others = np.mean([fin[k] for k in ("simple", "truncated", "resonant")])
        gain_pct = 100.0 * (1.0 - fin["interrupted"] / others)
        notes.append(f"interrupted {fin['interrupted']:.1f} s is {abs(gain_pct):.0f} % "
                     f"{'quicker' if gain_pct >= 0 else 'slower'} than the mean "
                     f"of the others ({others:.1f} s)")
    else:
        gain_pct = None
    meets = [k for k, v in laws.items() if v["meets_noise_limit"]]
    notes.append(f"noise limit at 10 Hz met by: {', '.join(meets) if meets else 'none'}")
    out = {}
    if dof == "Y":
        py = paper["yaw_settling_time_s"]
        out["paper"] = {"settling_time_s": dict(py), "interrupted_decay_time_s": paper["yaw_interrupted_decay_time_s"],
                        "interrupted_quicker_than_mean_pct": 15.0, "all_meet_noise_limit": True}
        for k in MULTIMODE_LAWS:
            if k in fin:
                notes.append(f"{k}: {fin[k]:.1f} s vs paper {py[k]} s ({100 * (fin[k] / py[k] - 1):+.0f} %)")
        notes.append("why: the public 2005 parameter set (quad-parameters.md) and our OSEM placement "
                     "differ from the production-series model the paper used, and our low-passes "
                     "are re-optimised for this plant (the paper's was tuned for its own)")
    elif dof == "L":
        out["paper"] = {"multimode_floor_s": paper["x_multimode_floor_s"]}
        taus = {k: v["decay_time_s"] for k, v in laws.items()
                if v["decay_time_s"] is not None and math.isfinite(v["decay_time_s"])}
        if taus:
            best = min(taus, key=taus.get)
            notes.append(
                f"best multi-mode x damping (1/e) time {taus[best]:.1f} s ({best}; settling "
                f"{laws[best]['settling_time_s']:.1f} s) vs the paper's 'could not be reduced "
                f"below about {paper['x_multimode_floor_s']:g} s' (read as the 1/e time, as the "
                "yaw figure of ~9 s before it); the gap is the price of the modulus-margin "
                "target at every crossing (docs/multimode.md)")
    else:
        out["paper"] = {"note": "the paper reports 'broadly similar results' for pitch, z and y; no numbers"}
    if gain_pct is not None:
        out["interrupted_quicker_than_mean_pct"] = _r(gain_pct, 4)
    out["difference"] = "; ".join(notes)
    return out
