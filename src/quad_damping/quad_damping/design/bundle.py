"""``quad-design bundle``: every law designed for one suspension, in one directory.

:func:`design_bundle` designs, for the suspension ``S`` (a YAML path or a name in
``config/``), with the suite's existing optimisers and constraints:

* the velocity law and the four multi-mode laws for every DOF
  (:func:`quad_damping.design.multimode_study.design_all`: phase margin ~30 deg at the
  top crossing, modulus margin 0.5 at every crossing, the noise limit at 10 Hz on the
  lowest stage, one sample of loop delay at the bundle's rate);
* the modal law for every estimator family (:func:`quad_damping.design.modal_study.design_families`:
  the R sweep of Eqs. 12-13), damping the modes below ``S``'s ``damped_below_hz``; the
  hybrid law runs its L family with the interrupted multi-mode law;
* the gain states (the 'damped' multipliers of
  :func:`quad_damping.design.multimode_study.damped_multipliers`).

The design inputs are the shipped ones (``config/multimode_design.yaml``'s inputs,
``config/modal_design.yaml``'s families, filter and study settings,
``config/gain_states.yaml``'s states, limit and ramp), with ``S``'s own noise limits,
damped modes and the loop delay of the bundle's rate. For the shipped quad they are the
shipped files' own, and the bundle reproduces them (tested); ``config/`` is the quad's
bundle. The directory then holds the three design files and ``bundle.yaml``
(:mod:`quad_damping.control.bundle`).

:func:`evaluate_bundle` judges every law of a bundle on the full closed loop of ``S``
(all stages and DOFs, the true OSEM geometry, gain state 'damping'): stable when the
continuous loop and the sampled loop at the bundle's rate are; per DOF the 2 % settling
time and 1/e decay time at the lowest stage after a unit impulse at that DOF's Euler
sensor input, and the lowest stage's ASD at 10 Hz from the six OSEM noises against the
suspension's limit. ``quad-design bundle --json`` prints it.
"""

from __future__ import annotations

import copy
import hashlib
import json
import multiprocessing as mp
import os
import sys
import threading
import time
from pathlib import Path

import numpy as np
import yaml

from quad_msgs_tools.conventions import DOFS
from quad_plant_sim import noise as qnoise
from quad_plant_sim import suspension as qsus

from quad_damping.control import load_design, load_gain_states, modal
from quad_damping.control.bundle import (BUNDLE_FILE, DESIGN_FILES, SUITE_VERSION,
                                         BundleError, check_bundle, load_bundle)
from quad_damping.control.stack import NodeLawStack
from quad_damping.design import lawss
from quad_damping.design import multimode_study as ms
from quad_damping.design.analysis import impulse_metrics
from quad_damping.design.numerics import jsonable, single_threaded_blas
from quad_damping.design.statespace import noise_asd

__all__ = ["design_bundle", "evaluate_bundle", "describe_bundle", "bundle_inputs",
           "add_subcommands", "JSON_LAWS"]

#: The laws a bundle is judged on (``off`` has nothing to judge).
JSON_LAWS = ("velocity", "simple", "truncated", "interrupted", "resonant", "modal", "hybrid")

#: Horizon and step of the impulse responses of the judgement [s] (the multi-mode
#: study's MIMO evaluation uses 300 s at 0.05 s).
_T_END_S, _DT_S = 300.0, 0.05
#: Noise evaluation frequency [Hz] (Table I).
_F_NOISE_HZ = 10.0


def _r(x, n):
    return float(f"{float(x):.{n}g}")


def _digest(obj):
    text = json.dumps(jsonable(obj), sort_keys=True, separators=(",", ":"))
    return "sha256:" + hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def bundle_inputs(suspension, fs=256.0):
    """The design inputs of a bundle for ``suspension`` at ``fs`` [Hz] (see module doc).

    Returns
    -------
    dict
        ``multimode`` (the ``design_inputs`` mapping), ``modal`` (the ``modal`` mapping,
        R values the shipped ones as start points), ``gain_states`` (the gain-state
        file's mapping without the 'damped' state, which is designed), ``n_damped``.
    """
    sus = qsus.load(suspension)
    mm = copy.deepcopy(load_design()["design_inputs"])
    mm["targets"]["noise_limits"] = {d: float(sus.noise_limits_at_10hz[d]) for d in DOFS}
    # one sample of loop delay at the bundle's rate, to 2 digits (256 Hz: 0.0039 s)
    mm["targets"]["loop_delay_s"] = _r(1.0 / float(fs), 2)
    mcfg = copy.deepcopy(modal.load_modal_config())
    mcfg["suspension"] = sus.ref
    f = sus.model.frequencies_hz()
    n_damped = sus.damped_modes(f)
    if sus.damped_below_hz is not None:
        mcfg["n_undamped"] = int(f.size - n_damped)
    else:
        n_damped = int(f.size - int(mcfg.get("n_undamped", 2)))
    lim = mcfg["study"]["limits_at_10hz"]
    mcfg["study"]["limits_at_10hz"] = {d: float(sus.noise_limits_at_10hz[d]) for d in lim}
    g = copy.deepcopy(load_gain_states())
    return {"multimode": mm, "modal": mcfg, "gain_states": g, "n_damped": n_damped}


# ------------------------------------------------------------------------- modal part

def _modal_R(sus_path, cfg):
    """Optimised R per family for the suspension (plain data: picklable)."""
    from quad_damping.design import modal_study as mstudy
    with single_threaded_blas():
        sus = qsus.load(sus_path)
        ctx = mstudy.StudyContext(model=sus.model, cfg=cfg,
                                  sensing=sus.geometry.sensing_matrix(np.zeros((6, 6))))
        design = modal.design_modal(ctx.model, cfg)
        design, results = mstudy.design_families(ctx, list(design.families), design)
    return {f: {"R_opt": r["R_opt"], "cost": r["cost"]} for f, r in results.items()}


def _pool(workers):
    """A process pool for the modal job and the multi-mode jobs together (the modal R
    optimisation is the longest single job, so it goes first and the others fill the
    other workers), or None to run everything here: forked workers when this process
    is single-threaded (spawn re-imports scipy & co in every worker)."""
    n = (os.cpu_count() or 1) if workers is None else int(workers)
    n = min(n, os.cpu_count() or 1)
    if n < 2:
        return None
    import concurrent.futures as cf
    method = ("fork" if "fork" in mp.get_all_start_methods()
              and threading.active_count() == 1 else "spawn")
    return cf.ProcessPoolExecutor(n, mp_context=mp.get_context(method))


# ------------------------------------------------------------------------- files

def _write_yaml(path, header, doc):
    text = "".join(f"# {line}\n" if line else "#\n" for line in header.splitlines())
    Path(path).write_text(text + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None,
                                                width=100))


def _write_files(out, sus, inputs, designs, R, damped, provenance):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    mm_path = out / DESIGN_FILES["multimode"]
    _write_yaml(mm_path, (
        f"Multi-mode designs of {sus.name} ({sus.ref}), part of a design bundle (bundle.yaml).\n"
        "Design inputs: those of config/multimode_design.yaml (units and sources there),\n"
        "with this suspension's noise limits (targets.noise_limits, m or rad /sqrt(Hz)\n"
        "at 10 Hz on its lowest stage) and the loop delay of the bundle's rate\n"
        "(targets.loop_delay_s, s)."), {"design_inputs": inputs["multimode"]})
    ms.write_design(designs, mm_path, provenance=provenance)
    mcfg = copy.deepcopy(inputs["modal"])
    for fam, spec in mcfg["families"].items():
        r = R[fam]["R_opt"]
        spec["R"] = _r(r, 3) if np.ndim(r) == 0 else [_r(x, 3) for x in r]
    _write_yaml(out / DESIGN_FILES["modal"], (
        f"Modal design of {sus.name} ({sus.ref}), part of a design bundle (bundle.yaml).\n"
        "Inputs: config/modal_design.yaml (units and sources there) with this suspension,\n"
        "its undamped modes (n_undamped, count, from its damped_below_hz) and its noise\n"
        "limits (study.limits_at_10hz); families' R [m^2 or rad^2 per unit of Q]\n"
        f"optimised by `{provenance}` (Eqs. 12-13; J per family: "
        + ", ".join(f"{f} {R[f]['cost']:.3g}" for f in R) + ")."), {"modal": mcfg})
    g = copy.deepcopy(inputs["gain_states"])
    g["gain_states"]["damped"] = {d: float(damped[d]["multiplier"]) for d in DOFS}
    _write_yaml(out / DESIGN_FILES["gain_states"], (
        f"Gain states of {sus.name} ({sus.ref}), part of a design bundle (bundle.yaml).\n"
        "Per-DOF multipliers (dimensionless) on every law's design gains. safe and damping:\n"
        "as config/gain_states.yaml; damped: multimode_study.damped_multipliers() on this\n"
        "bundle's designs (the smallest multiplier of 1.0 .. 0.3 with which every\n"
        "multi-mode law keeps its settling time within 1.25 x its nominal). output_limit_n\n"
        "[N] per coil and ramp_time_s [s]: as config/gain_states.yaml."), g)
    return out


def describe_bundle(directory, suspension, fs=256.0, provenance="quad-design bundle",
                    inputs=None):
    """Write ``bundle.yaml`` for the design files in ``directory`` (made for
    ``suspension`` at ``fs`` [Hz]); returns its path.

    The design inputs recorded are read back from the files (the multi-mode inputs and
    the modal configuration), with a digest of each file.
    """
    sus = qsus.load(suspension)
    d = Path(directory)
    files = {k: d / name for k, name in DESIGN_FILES.items()}
    missing = [str(p) for p in files.values() if not p.is_file()]
    if missing:
        raise BundleError(f"{d}: not every design file is there: missing {missing}")
    mm = load_design(files["multimode"])
    mcfg = modal.load_modal_config(files["modal"])
    f = sus.model.frequencies_hz()
    n_und = int(mcfg.get("n_undamped", 2))
    doc = {"bundle": {
        "suspension": {"name": sus.name, "file": sus.ref, "osems": qsus.reference(sus.osem_path),
                       "stages": list(sus.stages), "modes": int(f.size)},
        "fingerprint": sus.fingerprint(fs),
        "sample_rate_hz": float(fs),
        "suite_version": SUITE_VERSION,
        "generated_by": provenance,
        "generated_utc": time.strftime("%Y-%m-%d", time.gmtime()),
        "design_inputs": {
            "damped_below_hz": sus.damped_below_hz,
            "damped_modes": int(f.size - n_und),
            "noise_limits_at_10hz": mm["design_inputs"]["targets"]["noise_limits"],
            "loop_delay_s": mm["design_inputs"]["targets"].get("loop_delay_s"),
            "phase_margin_deg": mm["design_inputs"]["targets"]["phase_margin_deg"],
            "modulus_margin": mm["design_inputs"]["optimiser"].get("modulus_margin"),
            "modal_R": {k: v["R"] for k, v in mcfg["families"].items()},
            "multimode_inputs_digest": _digest(mm["design_inputs"]),
            "modal_config_digest": _digest(mcfg),
        },
        "files": dict(DESIGN_FILES),
    }}
    path = d / BUNDLE_FILE
    _write_yaml(path, (
        f"Design bundle of {sus.name}: the design files beside this one were made for the\n"
        "suspension and sample rate below. The damping node (at configure) and bring-up\n"
        "refuse to run them on a suspension with another fingerprint (a hash of the\n"
        "physical parameters and the sample rate; quad_plant_sim.suspension.fingerprint)\n"
        "or at a lower rate. Written by quad-design bundle (do not edit)."), doc)
    return path


def design_bundle(suspension, out, fs=256.0, workers=None, progress=None, parallel=True):
    """Design every law for ``suspension`` and write the bundle to ``out``.

    Parameters
    ----------
    suspension : str or path
        A suspension YAML path or a name in ``config/``.
    out : str or path
        The bundle directory (created; its files are replaced).
    fs : float
        Sample rate the bundle is for [Hz] (the loop delay of the designs is one sample).
    workers : int, optional
        Processes of the multi-mode design (default the CPUs).
    progress : callable(str), optional
    parallel : bool
        Run the modal R optimisation in a process beside the multi-mode design.

    Returns
    -------
    dict
        ``directory``, ``timing_s`` (``multimode``, ``modal``, ``gain_states``, ``total``
        wall), ``n_damped``.
    """
    say = progress or (lambda s: None)
    t0 = time.perf_counter()
    from quad_msgs_tools.paths import config_dir
    if Path(out).resolve() == config_dir().resolve():
        raise BundleError(f"{out} is the suite's config/ directory, whose commented files are "
                          "the inputs of every bundle (and the quad's bundle, which "
                          "`quad-design bundle` reproduces); write a bundle elsewhere")
    sus = qsus.load(suspension)
    inputs = bundle_inputs(sus, fs)
    provenance = f"quad-design bundle --suspension {sus.ref} --rate {float(fs):g}"
    say(f"bundle for {sus.name} ({sus.path}), {len(sus.stages)} stages, "
        f"{sus.model.n} modes, {inputs['n_damped']} damped, at {float(fs):g} Hz")
    pool = _pool(workers) if parallel else None
    try:
        t1 = time.perf_counter()
        if pool is not None:
            fut = pool.submit(_modal_R, str(sus.path), inputs["modal"])
        designs = ms.design_all(inputs=inputs["multimode"], workers=1 if pool is None else None,
                                suspension=str(sus.path), saved={}, executor=pool)
        t_mm = time.perf_counter() - t1
        say(f"multi-mode and velocity laws designed ({t_mm:.1f} s)")
        t1 = time.perf_counter()
        R = fut.result() if pool is not None else _modal_R(str(sus.path), inputs["modal"])
        t_modal_wait = time.perf_counter() - t1
    finally:
        if pool is not None:
            pool.shutdown()
    say("modal families designed: " + ", ".join(f"{f} R={v['R_opt']}" for f, v in R.items()))
    t1 = time.perf_counter()
    with single_threaded_blas():
        damped = ms.damped_multipliers(
            sus.model, {"design_inputs": inputs["multimode"], "designs": designs},
            sensing=sus.geometry.sensing_matrix())
    t_gs = time.perf_counter() - t1
    _write_files(out, sus, inputs, designs, R, damped, provenance)
    describe_bundle(out, sus, fs, provenance)
    total = time.perf_counter() - t0
    say(f"wrote {out} ({total:.1f} s)")
    return {"directory": str(Path(out).resolve()), "n_damped": inputs["n_damped"],
            "timing_s": {"multimode": t_mm, "modal_wait": t_modal_wait, "gain_states": t_gs,
                         "total": total}}


# ------------------------------------------------------------------------- judgement

def _judge(sus, law, fs):
    """``{"stable", "max_real_pole_per_s", "max_abs_z", "dofs": {...}}`` of one built law."""
    model, geo = sus.model, sus.geometry
    cl, acl = lawss.continuous_closed_loop(model, geo, law)
    acl.modal()
    mr = float(np.max(acl.poles().real))
    z = lawss.sampled_closed_loop_poles(model, geo, law)
    mz = float(np.max(np.abs(z)))
    names = list(model.dof_names)
    bottom = model.stages[-1]
    S, _ = lawss.law_matrices(law)
    osem = float(np.asarray(qnoise.osem_noise_asd(np.array([_F_NOISE_HZ])))[0])
    rows = [names.index(f"{bottom}.{d}") for d in DOFS]
    asd = noise_asd(cl["A"], cl["B_noise"] @ S, cl["C_pos"][rows], _F_NOISE_HZ,
                    np.full(6, osem))
    limits = sus.noise_limits_at_10hz
    dofs = {}
    for i, d in enumerate(DOFS):
        met = impulse_metrics(acl, rows[i], i, t_end=_T_END_S, dt=_DT_S)
        dofs[d] = {"settling_time_s": met["settling_time_s"], "decay_time_s": met["decay_time_s"],
                   "noise_at_10hz": float(asd[i]), "noise_limit_at_10hz": float(limits[d])}
    # Re s of the undamped modes of a Q = 1e6 suspension is ~ -3e-6 /s; round-off of
    # these eigenproblems ~1e-9 /s: the robustness study's threshold separates them
    from quad_damping.design.robustness import STABILITY_TOL
    stable = bool(mr < STABILITY_TOL and mz < 1.0)
    return {"stable": stable, "max_real_pole_per_s": mr, "max_abs_z": mz, "dofs": dofs}


def evaluate_bundle(suspension, directory, fs=None, laws=JSON_LAWS):
    """Judge every law of a bundle on the full closed loop of ``suspension``.

    Parameters
    ----------
    suspension : str, path or Suspension
    directory : str or path
        The bundle (its fingerprint must be the suspension's).
    fs : float, optional
        Sample rate [Hz] (default the bundle's).
    laws : sequence of str

    Returns
    -------
    dict
        ``{"suspension", "fingerprint", "sample_rate_hz", "modes", "laws": {law:
        {"stable", "dofs": {DOF: {"settling_time_s", "decay_time_s", "noise_at_10hz",
        "noise_limit_at_10hz"}}, ...}}}`` (modal and hybrid per DOF, with the families
        the modal law damps).

    Raises
    ------
    BundleError
        The bundle is not the suspension's.
    """
    sus = qsus.load(suspension)
    doc = load_bundle(directory)
    fs = float(doc["sample_rate_hz"] if fs is None else fs)
    reason = check_bundle(directory, sus, fs)
    if reason:
        raise BundleError(reason)
    stack = NodeLawStack(fs, suspension=sus, designs=str(directory))
    out = {"suspension": sus.name, "fingerprint": sus.fingerprint(fs), "sample_rate_hz": fs,
           "modes": int(sus.model.n), "laws": {}}
    with single_threaded_blas():
        for name in laws:
            law = stack.build(name, "damping")
            res = _judge(sus, law, fs)
            if name in ("modal", "hybrid"):
                design = law.design if name == "modal" else law.modal.design
                fams = (design.families if name == "modal"
                        else {k: v for k, v in design.families.items() if k in law.modal.families})
                res["families"] = {k: [DOFS[c] for c in f.channels] for k, f in fams.items()}
            out["laws"][name] = res
    return out


# ------------------------------------------------------------------------- CLI

def add_subcommands(subparsers):
    """Add ``bundle`` to the ``quad-design`` argument parser."""
    p = subparsers.add_parser(
        "bundle", help="design every law for a suspension into a design bundle DIR",
        description="Design the velocity, multi-mode (every DOF), modal (every family) and "
                    "hybrid laws and the gain states for a suspension and write them with "
                    "bundle.yaml (name, fingerprint, rate, version, inputs, date) to DIR.")
    p.add_argument("--suspension", default=qsus.DEFAULT_SUSPENSION,
                   help="suspension YAML path or name in config/ (default the aLIGO quad)")
    p.add_argument("--out", required=True, metavar="DIR", help="bundle directory (created)")
    p.add_argument("--rate", type=float, default=256.0,
                   help="sample rate the designs are for [Hz] (default 256)")
    p.add_argument("--workers", type=int, default=None,
                   help="processes of the multi-mode design (default: the CPUs)")
    p.add_argument("--json", action="store_true",
                   help="print every law's judgement on the full closed loop as JSON")
    p.set_defaults(func=run_bundle)
    return p


def run_bundle(args):
    """``quad-design bundle``: returns the exit code."""
    if not (np.isfinite(args.rate) and args.rate > 0):
        print(f"quad-design: error: --rate must be > 0 Hz, got {args.rate}", file=sys.stderr)
        return 2
    say = (lambda s: print(f"[bundle] {s}", file=sys.stderr, flush=True))
    res = design_bundle(args.suspension, args.out, fs=args.rate, workers=args.workers,
                        progress=say)
    report = evaluate_bundle(args.suspension, args.out)
    if args.json:
        print(json.dumps(jsonable(report), indent=1))
    else:
        print(f"bundle {res['directory']} for {report['suspension']} "
              f"({report['fingerprint']}, {report['sample_rate_hz']:g} Hz, "
              f"{report['modes']} modes; {res['timing_s']['total']:.1f} s)")
        for law, r in report["laws"].items():
            worst = max(r["dofs"].values(), key=lambda e: e["settling_time_s"])
            print(f"  {law:<12} {'stable' if r['stable'] else 'UNSTABLE':<9} slowest settling "
                  f"{worst['settling_time_s']:.1f} s")
    return 0 if all(r["stable"] for r in report["laws"].values()) else 1

