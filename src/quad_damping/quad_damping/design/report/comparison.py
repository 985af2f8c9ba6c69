"""The "paper vs this suite" table: the studies' numbers against ``config/paper_reference.yaml``.

One row per number the paper reports, each with both values, the difference, a verdict
and the reason for the difference; a failed study's rows keep the paper's number and
say why the suite's is not available.
"""

import math

from quad_damping.design.report.common import MULTIMODE_LAWS, STUDIES, _finite, _fmt, _jsonable
from quad_damping.design.report.reference import load_paper_reference

__all__ = ["AGREE_REL", "comparison_rows"]


def _diff(suite, paper, unit="", digits=2, relative=True):
    """``suite - paper`` as text: absolute and (optionally) relative."""
    if not (_finite(suite) and _finite(paper)):
        return "n/a"
    d = float(suite) - float(paper)
    rel = f" ({100.0 * d / float(paper):+.0f} %)" if relative and float(paper) != 0 else ""
    ds = f"{d:+.0f}" if 1e2 <= abs(d) < 1e6 else f"{d:+.{digits}g}"
    return f"{ds} {unit}".rstrip() + rel


#: A number "agrees" with the paper's when within this fraction of it.
AGREE_REL = 0.10


def _row(section, quantity, source, paper, suite, difference, reason, paper_value=None,
         suite_value=None, key=None, verdict=None):
    r = {"section": section, "quantity": quantity, "source": source, "paper": paper,
         "suite": suite, "difference": difference, "reason": reason,
         "paper_value": _jsonable(paper_value), "suite_value": _jsonable(suite_value),
         "key": key}
    r["verdict"] = verdict or _verdict(r)
    return r


def _verdict(r):
    """``agrees``, ``differs``, ``not comparable``, ``suite only`` or ``n/a`` for one row."""
    k, p, s = r["key"] or "", r["paper_value"], r["suite_value"]
    if s is None or r["suite"] == "n/a":
        return "n/a"
    if k == "modal.R_opt_x":
        return "not comparable"
    if k.startswith("modal.family."):
        return "suite only"
    if k.startswith("plant.ref2005."):
        if not (isinstance(p, list) and isinstance(s, list) and len(p) == len(s)):
            return "differs"
        dev = max(abs(a / b - 1.0) for a, b in zip(s, p))
        return "agrees" if dev <= 1e-3 else "differs"
    if isinstance(p, bool) or isinstance(s, bool):
        return "agrees" if p == s else "differs"
    if not (_finite(p) and _finite(s)):
        return "differs"
    p, s = float(p), float(s)
    if k in ("plant.n_modes", "plant.modes_below_5hz"):
        return "agrees" if s == p else "differs"
    if k == "modal.J_x":
        return "agrees" if s < p else "differs"
    if k in ("modal.decay_x", "modal.noise_x"):
        return "agrees" if s <= p else "differs"
    if k == "multimode.x_floor":
        return "agrees" if (1.0 - AGREE_REL) * p <= s <= 1.5 * p else "differs"
    if p == 0:
        return "agrees" if s == 0 else "differs"
    return "agrees" if abs(s / p - 1.0) <= AGREE_REL + 1e-12 else "differs"   # 1e-12: round-off at the edge


def _tally(rows):
    out = {}
    for r in rows:
        out[r["verdict"]] = out.get(r["verdict"], 0) + 1
    return out


def _tally_text(rows):
    t = _tally(rows)
    order = ("agrees", "differs", "not comparable", "suite only", "n/a")
    return ", ".join(f"{t[v]} {v}" for v in order if v in t)


def _unavailable(section, quantity, source, paper_text, paper_value, key, study, why):
    return _row(section, quantity, source, paper_text, "n/a", "n/a",
                f"not available: the {study} study failed ({why})", paper_value, None, key)


def _plant_rows(ref, st):
    P = ref["plant"]
    sec = "Plant"
    specs = [
        ("plant.lowest_x_mode", "lowest x (L) mode", "Sec. II", P["lowest_x_mode_hz"], "Hz"),
        ("plant.highest_roll_mode", "highest roll (R) mode", "Sec. II", P["highest_roll_mode_hz"], "Hz"),
        ("plant.n_modes", "rigid-body modes", "Sec. II", P["n_modes"], ""),
        ("plant.modes_below_5hz", "modes below ~5 Hz (to be damped)", "Sec. II", P["modes_below_5hz"], ""),
        ("plant.undamped_bounce", "undamped vertical bounce mode", "Sec. II", P["undamped_bounce_hz"], "Hz"),
        ("plant.undamped_roll", "undamped roll mode of the lowest stage", "Sec. II / Table I caption",
         P["undamped_roll_hz"], "Hz"),
    ]
    if not st["ok"]:
        rows = [_unavailable(sec, q, s, _fmt(v, u), v, k, "plant", st["error"]) for k, q, s, v, u in specs]
        for fam in ref["reference_modes_2005_hz"]:
            rows.append(_unavailable(sec, f"{fam} modes of the 2005 parameter set", "quad-parameters.md",
                                     "see reference", None, f"plant.ref2005.{fam}", "plant", st["error"]))
        return rows
    r = st["result"]
    rows = []
    prod = ("the suite's model is the public May-2005 parameter set (quad-parameters.md); the "
            "paper used a production-series model, which quad-parameters.md says puts the lowest "
            "longitudinal mode near 0.43 Hz, the bounce near 9.7 Hz and the highest roll near 13.8 Hz")
    v = r["lowest_x_mode_hz"]
    rows.append(_row(sec, specs[0][1], specs[0][2], _fmt(P["lowest_x_mode_hz"], "Hz"), _fmt(v, "Hz", 4),
                     _diff(v, P["lowest_x_mode_hz"], "Hz"),
                     f"{prod}. The lowest L/P-family mode of the suite is {r['lowest_mode_hz']:.4g} Hz, "
                     f"dominated by {r['lowest_mode_dominant']}; the row gives the lowest mode "
                     "whose dominant coordinate is an L.", P["lowest_x_mode_hz"], v, specs[0][0]))
    v = r["highest_roll_mode_hz"]
    rows.append(_row(sec, specs[1][1], specs[1][2], "~" + _fmt(P["highest_roll_mode_hz"], "Hz"), _fmt(v, "Hz", 4),
                     _diff(v, P["highest_roll_mode_hz"], "Hz"),
                     f"{prod}. The suite's value equals the 2005 table's 12.4667 Hz.",
                     P["highest_roll_mode_hz"], v, specs[1][0]))
    v = r["n_modes"]
    rows.append(_row(sec, specs[2][1], specs[2][2], _fmt(P["n_modes"]), _fmt(v), _diff(v, P["n_modes"]),
                     "6 DOF x 4 rigid stages in both." if v == P["n_modes"] else
                     "the model's stage count differs from the quad's four.", P["n_modes"], v, specs[2][0]))
    v = r["modes_below_5hz"]
    extra = r["modes_5_to_6hz"]
    reason = ("same count." if v == P["modes_below_5hz"] else
              f"the paper's '~5 Hz' is approximate: in the 2005 set "
              f"{', '.join(f'{x:.3g} Hz' for x in extra) or 'no mode'} lie{'s' if len(extra) == 1 else ''} "
              f"between {P['damped_band_hz']:g} and {P['damped_band_hz'] + 1:g} Hz; the suite's modal design "
              f"damps the lowest {r['n_modes'] - 2} modes and leaves the two highest "
              f"({', '.join(f'{x:.3g}' for x in r['two_highest_hz'])} Hz) undamped, as the paper does.")
    rows.append(_row(sec, specs[3][1], specs[3][2], _fmt(P["modes_below_5hz"]), _fmt(v),
                     _diff(v, P["modes_below_5hz"]), reason, P["modes_below_5hz"], v, specs[3][0]))
    v = r["highest_bounce_mode_hz"]
    rows.append(_row(sec, specs[4][1], specs[4][2], "~" + _fmt(P["undamped_bounce_hz"], "Hz"),
                     _fmt(v, "Hz", 4), _diff(v, P["undamped_bounce_hz"], "Hz"),
                     f"{prod}. Equal to the 2005 table's 8.7621 Hz.", P["undamped_bounce_hz"], v, specs[4][0]))
    v = r["two_highest_hz"][-1]
    rows.append(_row(sec, specs[5][1], specs[5][2], _fmt(P["undamped_roll_hz"], "Hz"), _fmt(v, "Hz", 4),
                     _diff(v, P["undamped_roll_hz"], "Hz"),
                     "the paper is not consistent here: Sec. II gives the highest roll mode 'near "
                     "13 Hz' and, two paragraphs on, '(15 Hz mode)'; the suite's highest mode is the "
                     f"roll of the test-mass stage ({r['two_highest_dominant'][-1]} dominant), at the "
                     "2005 table's value.", P["undamped_roll_hz"], v, specs[5][0]))
    for fam, d in r["reference_2005"].items():
        dev = d["max_rel_dev"]
        suite_txt = ", ".join(f"{x:.4f}" for x in d["suite_hz"])
        ref_txt = ", ".join(f"{x:.4f}" for x in d["reference_hz"])
        if dev is None:
            rows.append(_row(sec, f"{fam} modes, 2005 parameter set [Hz]", "quad-parameters.md", ref_txt,
                             suite_txt, "n/a", d["note"], d["reference_hz"], d["suite_hz"],
                             f"plant.ref2005.{fam}"))
            continue
        rows.append(_row(sec, f"{fam} modes, 2005 parameter set [Hz]", "quad-parameters.md (not the paper)",
                         ref_txt, suite_txt, f"max {100 * dev:+.3f} %",
                         "the reference column is the 2005 model's own table; the residual comes from the "
                         "small pitch-roll products of inertia the suite's config assumes (the 2005 set has "
                         "none; docs/model.md: without them the worst deviation is 0.007 %, the table's "
                         "rounding).", d["reference_hz"], d["suite_hz"], f"plant.ref2005.{fam}"))
    return rows


def _velocity_rows(ref, st):
    V = ref["velocity_damping"]
    sec = "Velocity damping (Fig. 7)"
    specs = [("velocity.settling", "shortest 2 % settling, x, velocity damping at M0", "Fig. 7",
              V["settling_time_s"], "s", "settling_time_s"),
             ("velocity.decay", "shortest 1/e decay constant", "Sec. VI", V["decay_time_s"], "s", "decay_time_s"),
             ("velocity.damping", "damping strength at that optimum", "Fig. 7", V["damping_kg_per_s"],
              "kg/s", "damping_kg_per_s")]
    if not st["ok"]:
        return [_unavailable(sec, q, s, _fmt(v, u), v, k, "velocity", st["error"]) for k, q, s, v, u, _ in specs]
    r = st["result"]
    o = r["optimum"]
    study_reason = r.get("difference") or "the study gives no reason"
    rows = []
    for k, q, s, v, u, field in specs:
        sv = o.get(field)
        rows.append(_row(sec, q, s, _fmt(v, u), _fmt(sv, u), _diff(sv, v, u),
                         "study: " + study_reason if field != "settling_time_s" or not _finite(sv) or
                         abs(sv / v - 1) > 0.1 else
                         "within 10 %; the suite's 4-mass chain is the 2005 parameter set, the paper's a "
                         "production-series model. Study: " + study_reason, v, sv, k))
    return rows


def _why(difference):
    """The ``why:`` clause of a study's difference string, if there is one."""
    for part in (difference or "").split("; "):
        if part.startswith("why:"):
            return part[4:].strip()
    return None


def _multimode_rows(ref, st, velocity_st):
    M = ref["multimode"]
    sec = "Multi-mode damping (Sec. VI, Table II, Fig. 9)"
    t2 = M["table_II_settling_time_s"]
    specs = [(f"multimode.table_II.{law}", f"Table II: yaw settling to 2 %, {law} law", "Table II",
              t2[law], "s") for law in MULTIMODE_LAWS]
    specs += [("multimode.interrupted_quicker", "interrupted quicker than the mean of the others (yaw)",
               "Table II caption", M["interrupted_quicker_pct"], "%"),
              ("multimode.interrupted_decay", "interrupted law 1/e time (yaw)", "Sec. VI",
               M["interrupted_decay_time_s"], "s"),
              ("multimode.all_meet_noise", "all four laws meet the 10 Hz limit (yaw)", "Fig. 9",
               M["all_meet_noise_limit"], ""),
              ("multimode.x_floor", "best multi-mode x settling (the paper's floor)", "Sec. VI",
               M["x_floor_s"], "s")]
    if not st["ok"]:
        return [_unavailable(sec, q, s, ("~" if "floor" in k else "") + _fmt(v, u), v, k, "multi-mode",
                             st["error"]) for k, q, s, v, u in specs]
    reps = {r["dof"]: r for r in st["result"]["reports"]}
    y = reps["Y"]
    why = _why(y.get("difference")) or "the study gives no reason; not known"
    why = why[0].upper() + why[1:]
    rows = []
    for law in MULTIMODE_LAWS:
        e = y["laws"][law]
        sv = e["settling_time_s"]
        pm = e.get("phase_margin_deg")
        settles = _finite(sv)
        extra = "" if settles else (
            " With all six loops closed this design does not settle to 2 % within the study's horizon "
            f"({'the closed loop is unstable' if e.get('mimo_stable') is False else 'stable but too slow'}; "
            f"single channel on its family plant: {_fmt(e.get('siso_settling_time_s'), 's')}).")
        rows.append(_row(sec, f"Table II: yaw settling to 2 %, {law} law", "Table II", _fmt(t2[law], "s"),
                         _fmt(sv, "s"), _diff(sv, t2[law], "s") if settles else "does not settle",
                         f"{why}. This design: gain {_fmt(e.get('gain'))}, phase margin "
                         f"{_fmt(pm, 'deg')}, all six loops closed on the full model." + extra,
                         t2[law], sv, f"multimode.table_II.{law}", verdict=None if settles else "differs"))
    q = y.get("interrupted_quicker_than_mean_pct")
    fin = {k: v["settling_time_s"] for k, v in y["laws"].items() if _finite(v["settling_time_s"])}
    ranking = " < ".join(f"{k} {v:.1f} s" for k, v in sorted(fin.items(), key=lambda kv: kv[1]))
    unsettled = [k for k in MULTIMODE_LAWS if k not in fin]
    rows.append(_row(sec, "interrupted quicker than the mean of the others (yaw)", "Table II caption",
                     "~" + _fmt(M["interrupted_quicker_pct"], "%"), _fmt(q, "%"),
                     _diff(q, M["interrupted_quicker_pct"], "points", relative=False),
                     (f"not computable: {', '.join(unsettled)} does not settle. " if unsettled else "") +
                     f"follows from the four settling times above (ranking here: {ranking}); each law's "
                     "low-pass and gain are optimised by the suite for the shortest settling under the "
                     "phase-margin, modulus-margin and noise constraints, whereas the paper tuned its own "
                     "by hand; only the interrupted law's yaw low-pass is the paper's, tuned for the "
                     "paper's plant, so this row compares a fixed filter with three optimised ones (the "
                     "next row gives the like-for-like comparison).", M["interrupted_quicker_pct"], q,
                     "multimode.interrupted_quicker"))
    var = y.get("interrupted_generic_lowpass")
    if var is not None:
        qv = var.get("quicker_than_mean_of_others_pct")
        rows.append(_row(sec, "interrupted quicker than the mean of the others (yaw), all four low-passes "
                         "optimised", "Table II caption", "~" + _fmt(M["interrupted_quicker_pct"], "%"),
                         _fmt(qv, "%"), _diff(qv, M["interrupted_quicker_pct"], "points", relative=False),
                         f"the interrupted law given the same generic optimised low-pass as the other three "
                         f"settles in {_fmt(var.get('settling_time_s'), 's')} (1/e "
                         f"{_fmt(var.get('decay_time_s'), 's')}, phase margin "
                         f"{_fmt(var.get('phase_margin_deg'), 'deg')}): the quickest yaw law when "
                         "positive, as the paper found; the margin is smaller than the paper's, whose "
                         "other three low-passes were not optimised by the same procedure.",
                         M["interrupted_quicker_pct"], qv, "multimode.interrupted_quicker_generic_lp"))
    e = y["laws"]["interrupted"]
    dv = e["decay_time_s"]
    extra = ""
    if velocity_st["ok"] and _finite(dv):
        vd = velocity_st["result"]["optimum"]["decay_time_s"]
        extra = (f" The paper calls its 9 s 'a factor of two' above the ideal velocity damping; here "
                 f"the ratio is {dv / vd:.2f} (velocity optimum {vd:.2f} s, but on the x chain, "
                 "not yaw).")
    rows.append(_row(sec, "interrupted law 1/e time (yaw)", "Sec. VI", "~" + _fmt(M["interrupted_decay_time_s"], "s"),
                     _fmt(dv, "s"), _diff(dv, M["interrupted_decay_time_s"], "s"),
                     "the paper estimated the 1/e time from the 2 % settling time; the suite takes the "
                     "slowest pole carrying >= 2 % of the response (analysis.impulse_metrics). " + why + "."
                     + extra, M["interrupted_decay_time_s"], dv, "multimode.interrupted_decay"))
    meets = [law for law in MULTIMODE_LAWS if y["laws"][law].get("meets_noise_limit")]
    allm = len(meets) == len(MULTIMODE_LAWS)
    worst = max(MULTIMODE_LAWS, key=lambda k: (y["laws"][k].get("noise_at_10hz") or math.inf))
    we = y["laws"][worst]
    rows.append(_row(sec, "all four laws meet the 10 Hz limit (yaw)", "Fig. 9", _fmt(M["all_meet_noise_limit"]),
                     f"{_fmt(allm)} ({len(meets)}/4)", "same" if allm == M["all_meet_noise_limit"] else "differs",
                     f"the noise limit is a constraint of the suite's optimiser (designed to "
                     f"0.9 x the limit); highest: {worst} {_fmt(we.get('noise_at_10hz'), 'rad/sqrt(Hz)')} "
                     f"against {_fmt(we.get('noise_limit_at_10hz'))}." if allm else
                     f"not met by {', '.join(k for k in MULTIMODE_LAWS if k not in meets)} with all six "
                     "loops closed; the single-channel design met it (see the Table II section).",
                     M["all_meet_noise_limit"], allm, "multimode.all_meet_noise"))
    lx = reps.get("L")
    if lx is None:
        rows.append(_unavailable(sec, "best multi-mode x settling", "Sec. VI", f"~{M['x_floor_s']:g} s",
                                 M["x_floor_s"], "multimode.x_floor", "multi-mode", "no L report"))
    else:
        # the paper's "damping time" of x: compared with the 1/e time (the sentence follows
        # the yaw 1/e time of ~9 s; a 2 % settling time is ~4 x longer)
        fin = {k: v["decay_time_s"] for k, v in lx["laws"].items() if _finite(v["decay_time_s"])}
        best = min(fin, key=fin.get) if fin else None
        bv = fin.get(best)
        rows.append(_row(sec, "best multi-mode x damping (1/e) time (the paper's floor)", "Sec. VI",
                         f"~{M['x_floor_s']:g} s", f"{_fmt(bv, 's')} ({best})" if best else "n/a",
                         _diff(bv, M["x_floor_s"], "s"),
                         _floor_reason(bv, best, lx, M["x_floor_s"]) + " Study: " + (lx.get("difference") or ""),
                         M["x_floor_s"], bv, "multimode.x_floor"))
    return rows


def _ratio(e):
    n, lim = e.get("noise_at_10hz"), e.get("noise_limit_at_10hz")
    return n / lim if _finite(n) and _finite(lim) and lim > 0 else float("nan")


def _floor_reason(bv, best, lx, floor):
    if not _finite(bv):
        return "no multi-mode law settles x at all here (with all six loops closed); not known why."
    e = lx["laws"][best]
    pm = _fmt(e.get("phase_margin_deg"), "deg")
    mm = e.get("modulus_margin")
    if _finite(mm) and bv > 1.5 * floor:
        return (f"slower than the paper's ~{floor:g} s (best law {best}, phase margin {pm}, modulus "
                f"margin {mm:.2f}, 10 Hz noise at {_ratio(e):.2g} x the limit: all three constraints "
                "bind). The suite requires the modulus margin "
                "(closest approach of the loop to -1) >= 0.5 at every crossing, not only ~30 deg at the "
                "top one; docs/multimode.md measures the trade (faster x without it, but a loop that "
                "nearly touches -1 near 4 Hz and fails the sensing-error test). The paper's production "
                "model, and its hand-tuned x low-pass (not given), may allow more.")
    if bv < 0.9 * floor:
        return (f"below the paper's floor: the suite's plant (2005 set) and its re-optimised low-passes "
                f"allow more (best law {best}, phase margin {pm}, x noise limit met: "
                f"{_fmt(e.get('meets_noise_limit'))}); why the paper's production model could not is not known.")
    if bv <= 1.5 * floor:
        return (f"consistent with the paper's floor: no law settles x much faster than ~{floor:g} s under "
                f"the phase-margin and noise constraints (best {best}, phase margin {pm}).")
    ratio = (e["noise_at_10hz"] / e["noise_limit_at_10hz"]
             if _finite(e.get("noise_at_10hz")) and _finite(e.get("noise_limit_at_10hz")) else None)
    siso = e.get("siso_settling_time_s")
    facts = [f"best law {best}, phase margin {pm}"]
    if ratio is not None:
        facts.append(f"10 Hz noise {ratio:.2g} x the limit")
    if _finite(siso):
        facts.append(f"single-channel settling {siso:.3g} s")
    ruled_out = []
    if ratio is not None and ratio < 0.5:
        ruled_out.append("the noise limit (far from binding)")
    if _finite(siso) and siso > 1.5 * floor:
        ruled_out.append("the coupling of the six closed loops (the single channel is as slow)")
    return (f"far slower than the paper's ~{floor:g} s ({'; '.join(facts)}). "
            + (f"Not the cause: {' and '.join(ruled_out)}. " if ruled_out else "")
            + "Why the suite's x designs settle this slowly is not known; the paper does not give "
              "its x low-pass.")


def _modal_rows(ref, st, goal_s):
    Mo = ref["modal"]
    sec = "Modal damping (Sec. V, Figs. 4-5)"
    lim = ref["table_I"]["limits_at_10hz"]["L"]
    specs = [("modal.R_opt_x", "optimal R, x family", "Fig. 4", Mo["R_opt_x"], ""),
             ("modal.J_x", "cost J at the optimum, x", "Sec. V.B", Mo["J_at_optimum_below"], ""),
             ("modal.decay_x", "x 1/e decay time at the optimum (goal <= 10 s)", "Sec. V.B", goal_s, "s"),
             ("modal.noise_x", "x test-mass noise at 10 Hz (Table I limit)", "Fig. 5 / Table I", lim,
              "m/sqrt(Hz)")]
    if not st["ok"]:
        return [_unavailable(sec, q, s, _fmt(v, u), v, k, "modal", st["error"]) for k, q, s, v, u in specs]
    r = st["result"]
    fams = {f["family"]: f for f in r["families"]}
    x = fams.get("L")
    if x is None:
        return [_unavailable(sec, q, s, _fmt(v, u), v, k, "modal", "no L family") for k, q, s, v, u in specs]
    rows = []
    R = x["R_opt"]
    rows.append(_row(sec, "optimal R, x family", "Fig. 4", _fmt(Mo["R_opt_x"]), _fmt(R),
                     "not comparable",
                     "R weights the measurement against Q = diag(1/omega^2) on the modal state, so its "
                     "value depends on the eigenvector normalisation and units; the suite uses unit-2-norm "
                     "eigenvectors, SI units and Q on positions and velocities (config/modal_design.yaml), "
                     "the paper does not state its choices. The comparable outcome is J and the two "
                     f"requirements (next rows). {r['how']}.", Mo["R_opt_x"], R, "modal.R_opt_x"))
    J = x["cost"]
    rows.append(_row(sec, "cost J at the optimum, x", "Sec. V.B", f"< {Mo['J_at_optimum_below']:g}", _fmt(J),
                     "same (J < 1)" if J < Mo["J_at_optimum_below"] else "differs (J >= 1)",
                     "J = Ts^2 + N^2 as Eq. (12), with Ts the slowest test-mass 1/e time over the 10 s goal "
                     "and N the 10 Hz noise over the Table I limit. The paper's Ts is a 'settling time'; the "
                     "suite uses the 1/e time (the 2 % settling time is about 4x longer and could never "
                     "meet a 10 s normalisation, being ln(50) = 3.9 x the 1/e time of a single mode). Here "
                     f"Ts^2 = {(x['decay_time_s'] / goal_s) ** 2:.3g} and N^2 = "
                     f"{(x['noise_at_10hz'] / x['noise_limit_at_10hz']) ** 2:.3g}.",
                     Mo["J_at_optimum_below"], J, "modal.J_x"))
    d = x["decay_time_s"]
    rows.append(_row(sec, "x 1/e decay time at the optimum (goal <= 10 s)", "Sec. V.B", f"<= {goal_s:g} s",
                     _fmt(d, "s"), _diff(d, goal_s, "s"),
                     ("met" if d <= goal_s else "NOT met") + f" (2 % settling {_fmt(x['settling_time_s'], 's')}); "
                     + r["how"] + ".", goal_s, d, "modal.decay_x"))
    n = x["noise_at_10hz"]
    rows.append(_row(sec, "x test-mass noise at 10 Hz (Table I limit)", "Fig. 5 / Table I",
                     f"<= {lim:g} m/sqrt(Hz) (met)", _fmt(n, "m/sqrt(Hz)"),
                     f"{n / lim:.2f} x the limit" if _finite(n) else "n/a",
                     ("met, as in the paper" if x["meets_noise_limit"] else "NOT met") +
                     "; OSEM noise through the sensing matrix and the whole closed loop "
                     f"(Eq. 12 counts this term only). With ground motion added the total x ASD at "
                     f"{r['x_spectrum_at_10hz']['f_hz']:.3g} Hz is {r['x_spectrum_at_10hz']['total']:.3g} "
                     f"m/sqrt(Hz), {r['x_spectrum_at_10hz']['total'] / lim:.2g} x the limit: the ground "
                     "part passes the suspension's passive filtering whatever the damping does, and the "
                     "paper's Fig. 5 does not state the total against the limit.",
                     lim, n, "modal.noise_x"))
    for f in r["families"]:
        if f["family"] == "L":
            continue
        rows.append(_row(sec, f"family {f['family']}: 1/e time, 10 Hz noise", "Sec. V.B (no numbers)",
                         "requirements met (stated for x only)",
                         f"{_fmt(f['decay_time_s'], 's')}, {_fmt(f['noise_at_10hz'])} "
                         f"(limit {_fmt(f['noise_limit_at_10hz'])})",
                         f"goal {'met' if f['meets_decay_goal'] else 'NOT met'}, noise "
                         f"{'met' if f['meets_noise_limit'] else 'NOT met'}",
                         "the paper reports numbers for x only; shown for completeness.", None,
                         {"decay_time_s": f["decay_time_s"], "noise_at_10hz": f["noise_at_10hz"]},
                         f"modal.family.{f['family']}"))
    return rows


def _robustness_rows(ref, st):
    Rb = ref["robustness"]
    sec = "Robustness (Secs. V, VI.A, Fig. 6)"
    N0 = int(Rb["trials"])
    specs = []
    for test, label in (("parameter_variation", "parameter variation"), ("sensing_errors", "sensing errors +-10 %")):
        for ctrl in ("modal", "multimode"):
            specs.append((f"robustness.{test}.{ctrl}", f"{label}: {ctrl} unstable trials", test, ctrl))
    if not st["ok"]:
        return [_unavailable(sec, q, "Secs. V, VI.A", f"{Rb[t][c]}/{N0}", Rb[t][c], k, "robustness", st["error"])
                for k, q, t, c in specs]
    s = st["result"]
    rows = []
    for k, q, test, ctrl in specs:
        n = int(s[test][ctrl]["unstable"])
        N = int(s[test][ctrl]["trials"])
        p0 = Rb[test][ctrl] / N0
        mx = s[test][ctrl].get("max_real_pole")
        sd = math.sqrt(N * p0 * (1 - p0))
        expect = f"{p0 * N:.1f} +- {sd:.1f} (binomial) expected from the paper's rate in {N} trials"
        agree = abs(n - p0 * N) <= 2 * max(sd, 0.5)
        if Rb[test][ctrl] == n and N == N0:
            reason = "same count."
        elif n == 0 and Rb[test][ctrl] == 0:
            reason = "none unstable, as in the paper."
        elif agree:
            reason = f"consistent within sampling: {expect}."
        elif ctrl == "modal" and test == "parameter_variation":
            reason = (f"{expect}. The suite's nominal-model modal controller is "
                      f"{'more' if n < p0 * N else 'less'} tolerant than the paper's. Not known why: "
                      "the paper does not give its controller's gains or R for all families, nor how its "
                      "+-1 mm were drawn (per plane or per attachment point); the suite draws as "
                      "model.perturbed documents, on the 2005 parameter set.")
        else:
            reason = (f"{expect}; differs from the paper. Not known why: the paper reports the count only. "
                      f"Largest real part of a closed-loop pole over the trials: {_fmt(mx, '1/s')}.")
        cul = ((s.get("unstable_poles") or {}).get(test) or {}).get(ctrl)
        if n and cul:
            lo, hi = cul["frequency_hz_min"], cul["frequency_hz_max"]
            span = f"{lo:.3g} Hz" if abs(hi - lo) < 0.01 * hi else f"{lo:.3g}-{hi:.3g} Hz"
            reason += (f" Unstable poles of the trials at {span}; the worst trial's is nearest the nominal "
                       f"pole at {cul['nominal_frequency_hz']:.3g} Hz, Re(s) = {cul['nominal_real_per_s']:.3g} 1/s"
                       + (f" (1/e time {-1.0 / cul['nominal_real_per_s']:.3g} s)" if cul["nominal_real_per_s"] < 0
                          else "") + ".")
        if ctrl == "multimode" and n:
            reason += " Multi-mode controller tested: " + str(s.get("multimode_controller", "not recorded")) + "."
        if N != N0:
            reason += f" ({N} trials here, the paper {N0}; --trials {N0} for the same number.)"
        rows.append(_row(sec, q, "Secs. V, VI.A", f"{Rb[test][ctrl]}/{N0}", f"{n}/{N}",
                         f"{100.0 * (n / N - p0):+.0f} points", reason, Rb[test][ctrl], n, k,
                         verdict="agrees" if agree else "differs"))
    return rows


def _conclusion_rows(ref, st):
    """The paper's two qualitative conclusions (Sec. VII), judged from the studies' numbers."""
    C = ref["conclusions"]
    sec = "Conclusions (Sec. VII)"
    rows = []
    q1 = "x: modal damping settles faster than multi-mode damping"
    if st["modal"]["ok"] and st["multimode"]["ok"]:
        x = {f["family"]: f for f in st["modal"]["result"]["families"]}.get("L")
        lx = {r["dof"]: r for r in st["multimode"]["result"]["reports"]}.get("L")
        fin = {k: v["settling_time_s"] for k, v in (lx or {"laws": {}})["laws"].items()
               if _finite(v["settling_time_s"])}
        if x is not None and lx is not None:
            best = min(fin, key=fin.get) if fin else None
            ts = x["settling_time_s"]
            yes = bool(_finite(ts) and (best is None or ts < fin[best]))
            mm_txt = f"best multi-mode {_fmt(fin[best], 's')} ({best})" if best else "no multi-mode law settles"
            rows.append(_row(sec, q1, "Secs. VI, VII", _fmt(C["x_modal_faster"]),
                             f"{_fmt(yes)}: modal {_fmt(ts, 's')}, {mm_txt}, 2 % settling at the test mass", "same" if yes == C["x_modal_faster"]
                             else "differs", "from the modal x family and the multi-mode L rows above.",
                             C["x_modal_faster"], yes, "conclusion.x_modal_faster"))
    if not rows:
        why = "; ".join(f"{n}: {st[n]['error']}" for n in ("modal", "multimode") if not st[n]["ok"]) or "no x results"
        rows.append(_unavailable(sec, q1, "Secs. VI, VII", _fmt(C["x_modal_faster"]), C["x_modal_faster"],
                                 "conclusion.x_modal_faster", "modal or multi-mode", why))
    q2 = "multi-mode damping tolerates parameter variation better than modal"
    if st["robustness"]["ok"]:
        pv = st["robustness"]["result"]["parameter_variation"]
        nm, nmm = pv["modal"]["unstable"], pv["multimode"]["unstable"]
        N = pv["modal"]["trials"]
        # "better" only if the gap exceeds two standard deviations of the difference of
        # two binomial counts (observed rates; at least 0.5 so 0 vs 1 is no proof)
        sd = math.sqrt(sum(n * (1 - n / N) for n in (nm, nmm)))
        gap = nm - nmm
        yes = bool(gap > 2 * max(sd, 0.5))
        verdict_txt = ("yes" if yes else ("no, worse" if -gap > 2 * max(sd, 0.5) else "no clear difference"))
        rows.append(_row(sec, q2, "Secs. V, VI.A, VII", _fmt(C["multimode_more_robust"]),
                         f"{verdict_txt}: {nmm}/{N} multi-mode vs {nm}/{N} modal unstable",
                         "same" if yes == C["multimode_more_robust"] else "differs",
                         f"from the robustness rows above; 'yes' needs the gap ({gap}) to exceed two standard "
                         f"deviations of the difference ({2 * sd:.1f})"
                         + ("" if yes == C["multimode_more_robust"] else
                            "; the suite's multi-mode designs are far less robust than the paper's (see the "
                            "multi-mode robustness rows)") + ".",
                         C["multimode_more_robust"], yes, "conclusion.multimode_more_robust"))
    else:
        rows.append(_unavailable(sec, q2, "Secs. V, VI.A, VII", _fmt(C["multimode_more_robust"]),
                                 C["multimode_more_robust"], "conclusion.multimode_more_robust", "robustness",
                                 st["robustness"]["error"]))
    return rows


def comparison_rows(results, reference=None):
    """The "paper vs this suite" table from the studies' results.

    Parameters
    ----------
    results : dict
        As returned by :func:`run_studies` (a missing study counts as failed).
    reference : dict, optional
        :func:`load_paper_reference` output (default the config file).

    Returns
    -------
    list of dict
        One row per number the paper reports: ``section``, ``quantity``, ``source``,
        ``paper``, ``suite``, ``difference``, ``reason`` (text), ``paper_value``,
        ``suite_value`` (numbers or None), ``key`` (stable id), ``verdict``
        (``agrees`` within :data:`AGREE_REL` or two binomial standard deviations for the
        robustness counts, ``differs``, ``not comparable``, ``suite only``, ``n/a``).
    """
    ref = load_paper_reference(reference)
    missing = {"ok": False, "error": "not run", "result": None}
    st = {name: results.get(name, missing) for name in STUDIES}
    goal = float(ref["plant"]["decay_time_goal_s"])
    rows = []
    rows += _plant_rows(ref, st["plant"])
    rows += _velocity_rows(ref, st["velocity"])
    rows += _multimode_rows(ref, st["multimode"], st["velocity"])
    rows += _modal_rows(ref, st["modal"], goal)
    rows += _robustness_rows(ref, st["robustness"])
    rows += _conclusion_rows(ref, st)
    return rows
