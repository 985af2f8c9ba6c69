"""Design bundles: the design files of one suspension, and the check that they are its.

A bundle is a directory holding

* ``multimode_design.yaml`` -- the velocity and the four multi-mode laws, every DOF;
* ``modal_design.yaml`` -- the modal design (families, their ``R``), also used by hybrid;
* ``gain_states.yaml`` -- the gain states, coil limit and ramp time;
* ``bundle.yaml`` -- what the designs are for: the suspension's name and file, its
  :func:`quad_plant_sim.suspension.fingerprint` (a hash of the physical parameters and
  the sample rate), the sample rate, the suite version, the design inputs and the date.

``quad-design bundle`` writes one (:mod:`quad_damping.design.bundle`); the shipped
``config/`` directory is the aLIGO quad's. :func:`check_bundle` is what the damping
node (at configure) and bring-up ask before anything runs: the bundle's fingerprint
must be the suspension's at the bundle's sample rate, and the node may not run slower
than the bundle was designed for (its designs carry one sample of loop delay at that
rate; a faster rate has less delay, so it is accepted). Pure (no rclpy).

**A bundle made for a fitted suspension** (issue 16: the real suspension measured, the
model fitted to it, a bundle designed for the fit) is accepted too: the suspension file
that ``bundle.yaml`` names has ``fitted_from`` (the fingerprint of the nominal
suspension it was fitted from), that fingerprint is the running suspension's, the named
file is the one the bundle was made for (its fingerprint is the bundle's) and its OSEM
layout is the running suspension's (stage, names, positions, axes: the laws keep the
node's sensing and actuation, the OSEMs did not move). :func:`match_bundle` says which
suspension the designs are for (the running one, or the fitted one, whose model the
modal laws then use); :func:`check_bundle` only why not.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from quad_plant_sim import suspension as qsus
from quad_plant_sim.config import ConfigError

__all__ = ["BUNDLE_FILE", "DESIGN_FILES", "BundleError", "BundleMatch", "bundle_dir",
           "load_bundle", "bundle_files", "check_bundle", "match_bundle", "fitted_from",
           "SUITE_VERSION"]

#: The bundle's own description.
BUNDLE_FILE = "bundle.yaml"
#: The design files of a bundle, by what they hold.
DESIGN_FILES = {"multimode": "multimode_design.yaml", "modal": "modal_design.yaml",
                "gain_states": "gain_states.yaml"}
#: Version of the suite written into new bundles (setup.py's version).
SUITE_VERSION = "0.1.0"

_REQUIRED = ("suspension", "fingerprint", "sample_rate_hz")


class BundleError(ValueError):
    """A bundle that is missing, malformed or made for another plant (one-line message)."""


def bundle_dir(suspension, designs=None):
    """The bundle directory to use for ``suspension``.

    Parameters
    ----------
    suspension : Suspension, str or path
    designs : str or path, optional
        An explicit bundle directory; default the suspension's own (``control.designs``
        of its file).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    BundleError
        No directory given and the suspension names none.
    """
    if designs:
        return Path(designs).expanduser().resolve()
    sus = qsus.load(suspension)
    d = sus.designs_dir
    if d is None:
        raise BundleError(
            f"suspension {sus.name!r} ({sus.path}) names no design bundle (control.designs); "
            f"make one with `quad-design bundle --suspension {sus.path} --out DIR` and give "
            "it as --designs DIR (bring-up) or the damping node's `designs` parameter")
    return d


def load_bundle(directory):
    """The ``bundle.yaml`` mapping of a bundle directory (validated keys).

    Raises
    ------
    BundleError
        No such directory or file, not YAML, or a required key missing.
    """
    d = Path(directory)
    p = d / BUNDLE_FILE
    if not p.is_file():
        raise BundleError(f"{d} is not a design bundle (no {BUNDLE_FILE}); make one with "
                          "`quad-design bundle --suspension S --out DIR`")
    try:
        with open(p, encoding="utf-8") as fh:
            doc = yaml.safe_load(fh)
    except (OSError, yaml.YAMLError) as exc:
        raise BundleError(f"{p}: cannot read: {str(exc).splitlines()[0]}") from None
    doc = doc.get("bundle") if isinstance(doc, dict) and "bundle" in doc else doc
    if not isinstance(doc, dict):
        raise BundleError(f"{p}: expected a mapping")
    missing = [k for k in _REQUIRED if k not in doc or doc[k] in (None, "")]
    if missing:
        raise BundleError(f"{p}: missing {missing}")
    sus = doc["suspension"]
    if not isinstance(sus, dict) or "name" not in sus:
        raise BundleError(f"{p}: suspension must be a mapping with its name and file")
    return doc


def bundle_files(directory):
    """``{kind: path}`` of the bundle's design files that exist (kinds of
    :data:`DESIGN_FILES`)."""
    d = Path(directory)
    return {k: d / name for k, name in DESIGN_FILES.items() if (d / name).is_file()}


def fitted_from(suspension):
    """The nominal fingerprint a fitted suspension was fitted from, and its rate.

    Parameters
    ----------
    suspension : Suspension

    Returns
    -------
    (str or None, float or None)
        ``(fingerprint, sample_rate_hz)``: ``(None, None)`` for a suspension that is not
        a fit; the rate is None when the fit does not record the one its fingerprint was
        taken at (the bundle's and the node's rates are then tried).
    """
    f = getattr(suspension, "fitted_from", None)
    if f is None:
        return None, None
    if isinstance(f, str):
        fs = getattr(suspension, "fitted_from_rate_hz", None)
        return f, (None if fs is None else float(fs))
    get = f.get if isinstance(f, dict) else (lambda k, d=None: getattr(f, k, d))
    fp, fs = get("fingerprint"), get("sample_rate_hz")
    return (None if fp is None else str(fp)), (None if fs is None else float(fs))


@dataclass(frozen=True)
class BundleMatch:
    """What :func:`match_bundle` found.

    Attributes
    ----------
    reason : str or None
        Why the bundle must not run (one line), or None.
    design : Suspension or None
        The suspension the designs are for: the running one, or the fitted one the
        bundle was made for (None when refused).
    fitted : bool
        The bundle is a fitted suspension's (accepted by its ``fitted_from``).
    fingerprint : str or None
        The bundle's fingerprint (``bundle.yaml``).
    name : str or None
        The name of the suspension the bundle was made for (``bundle.yaml``).
    """

    reason: str | None
    design: object = None
    fitted: bool = False
    fingerprint: str | None = None
    name: str | None = None


def _named_suspension(directory, named):
    """The suspension file ``bundle.yaml`` names, loaded, or None (not loadable here)."""
    ref = named.get("file")
    if not ref:
        return None
    cands = [ref] + ([] if Path(ref).is_absolute() else [Path(directory) / ref])
    for c in cands:
        try:
            return qsus.load(c)
        except (ConfigError, OSError, ValueError):
            continue
    return None


def _same_layout(a, b):
    """Why the OSEM layouts of suspensions ``a`` and ``b`` differ, or None (stage, names
    and positions and axes exactly: a fit moves no OSEM)."""
    ga, gb = a.geometry, b.geometry
    if (ga.stage, tuple(ga.names)) != (gb.stage, tuple(gb.names)):
        return (f"OSEMs {gb.stage} {list(gb.names)}, not {ga.stage} {list(ga.names)}")
    for what in ("positions", "axes"):
        pa, pb = getattr(ga, what), getattr(gb, what)
        if not np.array_equal(pa, pb):
            i = int(np.argmax(np.any(pa != pb, axis=1)))
            return (f"OSEM {ga.names[i]} {what[:-1]} {pb[i].tolist()}, not "
                    f"{pa[i].tolist()}")
    return None


def match_bundle(directory, suspension, sample_rate_hz):
    """Whether the bundle in ``directory`` may run on ``suspension`` at this rate, and
    for which suspension its designs are (module docstring).

    Parameters
    ----------
    directory : str or path
        The bundle.
    suspension : Suspension, str or path
        The plant it is to run on (the node's).
    sample_rate_hz : float
        The rate it is to run at [Hz].

    Returns
    -------
    BundleMatch
    """
    try:
        sus = qsus.load(suspension)
    except ConfigError as exc:
        return BundleMatch(f"suspension: {exc}")
    try:
        doc = load_bundle(directory)
    except BundleError as exc:
        return BundleMatch(str(exc))
    try:
        fs_design = float(doc["sample_rate_hz"])
    except (TypeError, ValueError):
        return BundleMatch(f"{Path(directory) / BUNDLE_FILE}: sample_rate_hz is not a number")
    fs = float(sample_rate_hz)
    want = str(doc["fingerprint"])
    got = sus.fingerprint(fs_design)
    named = doc["suspension"]
    info = {"fingerprint": want, "name": named.get("name")}
    design, fitted, note = sus, False, ""
    fit = _named_suspension(directory, named)
    fp_from, fs_from = (None, None) if fit is None else fitted_from(fit)
    if fp_from is not None and fit.fingerprint(fs_design) == want:
        rates = [fs_from] if fs_from is not None else sorted({fs_design, fs})
        if fp_from in {sus.fingerprint(r) for r in rates}:
            why = _same_layout(sus, fit)
            if why:
                return BundleMatch(
                    f"design bundle {directory} was made for {fit.name!r} ({fit.path}), "
                    f"fitted from {sus.name!r} ({sus.path}), but its OSEM layout is not "
                    f"{sus.name!r}'s ({why}): refusing designs for other OSEMs", **info)
            design, fitted = fit, True
        else:
            note = f", fitted from fingerprint {fp_from}"
    if not fitted and got != want:
        return BundleMatch(
            f"design bundle {directory} was made for suspension {named.get('name')!r} "
            f"({named.get('file', '?')}, fingerprint {want}{note}), not for {sus.name!r} "
            f"({sus.path}, fingerprint {got} at {fs_design:g} Hz): refusing to run "
            "another plant's designs", **info)
    if fs < fs_design * (1 - 1e-12):
        return BundleMatch(
            f"design bundle {directory} for {sus.name!r} was designed at {fs_design:g} Hz "
            f"(one sample of loop delay); {fs:g} Hz has more delay than its margins "
            "allow: make a bundle at this rate (quad-design bundle --rate)", **info)
    return BundleMatch(None, design, fitted, **info)


def check_bundle(directory, suspension, sample_rate_hz):
    """Why the bundle in ``directory`` must not run on ``suspension`` at this rate, or None.

    Parameters
    ----------
    directory : str or path
        The bundle.
    suspension : Suspension, str or path
        The plant it is to run on.
    sample_rate_hz : float
        The rate it is to run at [Hz].

    Returns
    -------
    str or None
        One line naming both suspensions (a fingerprint mismatch, and not a bundle for a
        suspension fitted from this one), the two rates (too slow), or what is wrong with
        the bundle or the suspension (:func:`match_bundle`).
    """
    return match_bundle(directory, suspension, sample_rate_hz).reason
