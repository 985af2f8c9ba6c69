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
"""

from __future__ import annotations

from pathlib import Path

import yaml

from quad_plant_sim import suspension as qsus
from quad_plant_sim.config import ConfigError

__all__ = ["BUNDLE_FILE", "DESIGN_FILES", "BundleError", "bundle_dir", "load_bundle",
           "bundle_files", "check_bundle", "SUITE_VERSION"]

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
        One line naming both suspensions (a fingerprint mismatch), the two rates (too
        slow), or what is wrong with the bundle or the suspension.
    """
    try:
        sus = qsus.load(suspension)
    except ConfigError as exc:
        return f"suspension: {exc}"
    try:
        doc = load_bundle(directory)
    except BundleError as exc:
        return str(exc)
    try:
        fs_design = float(doc["sample_rate_hz"])
    except (TypeError, ValueError):
        return f"{Path(directory) / BUNDLE_FILE}: sample_rate_hz is not a number"
    want = str(doc["fingerprint"])
    got = sus.fingerprint(fs_design)
    named = doc["suspension"]
    if got != want:
        return (f"design bundle {directory} was made for suspension {named.get('name')!r} "
                f"({named.get('file', '?')}, fingerprint {want}), not for {sus.name!r} "
                f"({sus.path}, fingerprint {got} at {fs_design:g} Hz): refusing to run "
                "another plant's designs")
    fs = float(sample_rate_hz)
    if fs < fs_design * (1 - 1e-12):
        return (f"design bundle {directory} for {sus.name!r} was designed at {fs_design:g} Hz "
                f"(one sample of loop delay); {fs:g} Hz has more delay than its margins "
                "allow: make a bundle at this rate (quad-design bundle --rate)")
    return None
