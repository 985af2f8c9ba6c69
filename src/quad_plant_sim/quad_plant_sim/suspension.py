"""A suspension as the suite runs it: mechanics, OSEM layout, damping cutoff, fingerprint.

One argument names a suspension everywhere (``quad-model``, ``quad-design``, the
simulator and damping nodes, bring-up, the launch file): a YAML path or a name in the
suite's ``config/`` directory. :func:`resolve_path` turns it into a file, :func:`load`
into a :class:`Suspension`, which holds

* the validated :class:`~quad_plant_sim.config.SuspensionSpec` (any stage count and
  stage names);
* the OSEM layout of its top stage, from the file the suspension names (``osems:``,
  relative to the suspension file or a name in ``config/``; default the quad's
  ``quad_osems.yaml``), checked against the suspension: the layout's ``stage:`` must be
  the top stage, every OSEM must sit on or inside the top stage's outer size (its
  ``size_m`` or, without one, the uniform box of its mass and inertia) and the
  suspension-point spacing of the layout must be the model's (filled in from the model
  when the file gives none);
* the ``control`` section: which modes are damped (``damped_below_hz``), the lowest
  stage's noise limits at 10 Hz, and the directory of its design bundle;
* :meth:`Suspension.fingerprint`: a hash of the physical parameters (mechanics and OSEM
  geometry, not names of files or the suspension) and the sample rate, which design
  bundles carry so that a design is never run on another plant.

Pure (no rclpy); errors are :class:`~quad_plant_sim.config.ConfigError` naming the file
and the field.
"""

from __future__ import annotations

import functools
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from quad_msgs_tools.paths import config_dir

from .config import ConfigError, SuspensionSpec, load_suspension
from .osem import OsemGeometry, osem_geometry_from_dict

__all__ = ["Suspension", "load", "resolve_path", "reference", "fingerprint",
           "physical_parameters", "DEFAULT_SUSPENSION", "DEFAULT_OSEMS",
           "OSEM_POSITION_TOL_M", "SUSPENSION_POINT_TOL_M"]

#: The suite's default suspension (the aLIGO quad of the paper).
DEFAULT_SUSPENSION = "quad_aligo.yaml"
#: OSEM layout used when a suspension file names none (the quad's).
DEFAULT_OSEMS = "quad_osems.yaml"
#: How far an OSEM may sit outside the top stage's outer size [m]: the positions of a
#: layout file are printed to 0.1 mm and the flags stand on the faces (the quad's F1 is
#: 0.05 mm outside its equivalent box). Design choice.
OSEM_POSITION_TOL_M = 1e-3
#: Largest difference between a layout's suspension-point spacing and the model's [m]
#: (the quad's file: 0.4162 m against 0.41624 m). Design choice.
SUSPENSION_POINT_TOL_M = 1e-3


def resolve_path(name_or_path=DEFAULT_SUSPENSION):
    """The suspension file a name or path stands for.

    Looks for, in order: the path itself; ``config/NAME``; ``config/NAME.yaml``;
    ``config/suspensions/NAME/suspension.yaml``; ``config/suspensions/NAME.yaml``.

    Returns
    -------
    pathlib.Path
        Resolved (absolute).

    Raises
    ------
    ConfigError
        Nothing found (the message lists where it looked).
    """
    text = str(name_or_path)
    if not text:
        raise ConfigError("suspension: empty name")
    p = Path(text).expanduser()
    tried = [p]
    if p.is_file():
        return p.resolve()
    try:
        base = config_dir()
    except FileNotFoundError as exc:
        raise ConfigError(f"{text}: {exc}") from None
    stem = text[:-5] if text.endswith(".yaml") else text
    for c in (base / text, base / f"{stem}.yaml", base / "suspensions" / stem / "suspension.yaml",
              base / "suspensions" / f"{stem}.yaml"):
        tried.append(c)
        if c.is_file():
            return c.resolve()
    raise ConfigError(f"{text}: no such suspension (looked for "
                      + ", ".join(str(t) for t in tried) + ")")


def reference(path):
    """How to name a suspension file portably: its path relative to ``config/`` when it
    lies there (so a shipped bundle works on any install), else the absolute path."""
    p = Path(path).resolve()
    try:
        return str(p.relative_to(config_dir().resolve()))
    except (ValueError, FileNotFoundError):
        return str(p)


def _vec(a):
    return [float(x) for x in np.asarray(a, dtype=float).ravel()]


def physical_parameters(spec, geometry):
    """The numbers the fingerprint is made of (JSON-ready dict).

    Everything that sets the plant the designs are made for: gravity, loss, every
    stage's mass and inertia, every wire set's geometry and material, blades, and the
    OSEM geometry (stage, names in channel order, positions, axes, suspension-point
    spacing), and a fitted file's ``adjustments`` (only when it has them, so a nominal
    suspension's fingerprint is what it was before fitted files existed). Not the
    suspension's name, the files' names, the perturbation recipe, the fit parameters,
    the provenance, the controller's configured matrix errors or the control section
    (those are design inputs, recorded in the bundle beside the fingerprint).
    """
    stages = [[s.name, float(s.mass_kg), _vec(s.inertia_kg_m2)] for s in spec.stages]
    sets = []
    for w in spec.wire_sets:
        b = None if w.blades is None else [[list(t) for t in w.blades.tips],
                                            [float(k) for k in w.blades.stiffness_n_m],
                                            _vec(w.blades.axis)]
        sets.append([w.upper, w.lower, float(w.length_m), float(w.radius_m),
                     float(w.youngs_modulus_pa), _vec(w.upper_points_m),
                     _vec(w.lower_points_m), b,
                     None if w.vertical_span_m is None else float(w.vertical_span_m)])
    osems = {"stage": geometry.stage or spec.stage_names[0], "names": list(geometry.names),
             "positions_m": _vec(geometry.positions), "axes": _vec(geometry.axes),
             "suspension_point_to_com_m": _vec(geometry.suspension_point_to_com)}
    doc = {"gravity_m_s2": float(spec.gravity_m_s2), "mechanical_q": float(spec.mechanical_q),
           "damping_model": spec.damping_model, "stages": stages, "wire_sets": sets,
           "osems": osems}
    if spec.adjustments:
        doc["adjustments"] = spec.adjustments
    return doc


def fingerprint(spec, geometry, sample_rate_hz):
    """``'sha256:<16 hex>'`` of :func:`physical_parameters` and the sample rate [Hz].

    Floats enter by their shortest exact decimal form (``repr``), so the hash is the
    same on every machine for the same numbers, and any change of a number changes it.
    """
    doc = {"physical": physical_parameters(spec, geometry),
           "sample_rate_hz": float(sample_rate_hz)}
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"))
    return "sha256:" + hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


@dataclass(frozen=True)
class Suspension:
    """A loaded, checked suspension (see the module docstring; build with :func:`load`).

    Attributes
    ----------
    path : pathlib.Path
        The suspension file.
    spec : SuspensionSpec
    geometry : OsemGeometry
        The top stage's OSEM layout (``stage`` set, suspension-point spacing filled in).
    osem_path : pathlib.Path
        The layout file.
    """

    path: Path
    spec: SuspensionSpec
    geometry: OsemGeometry
    osem_path: Path

    @property
    def name(self):
        """The suspension's name (``suspension.name`` of its file)."""
        return self.spec.name

    @property
    def ref(self):
        """Portable reference to the file (:func:`reference`)."""
        return reference(self.path)

    @property
    def stages(self):
        """Stage names, top to bottom."""
        return self.spec.stage_names

    @property
    def top(self):
        """The top stage (the one with the OSEMs)."""
        return self.spec.stage_names[0]

    @property
    def bottom(self):
        """The lowest stage (where the noise requirement applies)."""
        return self.spec.stage_names[-1]

    @property
    def damped_below_hz(self):
        """Modes at or above this frequency are not damped [Hz] (None: not configured)."""
        return self.spec.control.damped_below_hz

    @property
    def noise_limits_at_10hz(self):
        """Lowest-stage noise limits at 10 Hz per DOF (dict) [m or rad /sqrt(Hz)]."""
        return dict(self.spec.control.noise_limits_at_10hz)

    @property
    def supervisor_settings(self):
        """The ``control.supervisor`` mapping as given (dict; empty when none): the
        supervisor's thresholds for this suspension, checked by quad_damping."""
        return dict(self.spec.control.supervisor)

    @property
    def damping_settings(self):
        """The ``control.damping`` mapping as given (dict; empty when none): the damping
        node's safety settings for this suspension, checked by quad_damping."""
        return dict(self.spec.control.damping)

    @property
    def designs_dir(self):
        """The suspension's own design bundle directory, or None if its file names none."""
        d = self.spec.control.designs
        return None if d is None else (self.path.parent / d).resolve()

    @property
    def is_default(self):
        """True for the suite's shipped aLIGO quad (config/quad_aligo.yaml with its
        config/quad_osems.yaml), whose model and matrices are the suite's defaults."""
        try:
            base = config_dir().resolve()
        except FileNotFoundError:
            return False
        return (self.path == (base / DEFAULT_SUSPENSION).resolve()
                and self.osem_path == (base / DEFAULT_OSEMS).resolve())

    @property
    def adjustments(self):
        """A fitted file's ``adjustments`` (dict), or None for a nominal suspension."""
        return self.spec.adjustments

    @property
    def fitted_from(self):
        """The fingerprint of the nominal suspension a fitted file was fitted from
        (``provenance.fitted_from.fingerprint``, at ``fitted_from_rate_hz``), or None."""
        prov = self.spec.provenance
        return None if prov is None else prov["fitted_from"]["fingerprint"]

    @property
    def fitted_from_rate_hz(self):
        """The sample rate [Hz] :attr:`fitted_from` was computed at, or None."""
        prov = self.spec.provenance
        return None if prov is None else prov["fitted_from"]["sample_rate_hz"]

    def nominal_fingerprint(self, sample_rate_hz):
        """The fingerprint of this suspension without its adjustments, at any rate [Hz]
        (equal to :attr:`fitted_from` at its rate: checked at load)."""
        from dataclasses import replace
        return fingerprint(replace(self.spec, adjustments=None, provenance=None),
                           self.geometry, sample_rate_hz)

    @functools.cached_property
    def model(self):
        """The linearised model (:func:`quad_plant_sim.model.build_model`; cached; the
        shared cached quad model for the default suspension). A fitted file's model is
        the nominal model adjusted with its ``adjustments`` (nominal rest lengths, as
        :meth:`~quad_plant_sim.model.SuspensionModel.adjusted`)."""
        from .model import build_model, build_quad_model
        if self.is_default:
            return build_quad_model()
        return build_model(self.spec)

    def fingerprint(self, sample_rate_hz):
        """:func:`fingerprint` of this suspension at ``sample_rate_hz`` [Hz]."""
        return fingerprint(self.spec, self.geometry, sample_rate_hz)

    def matrices(self):
        """Nominal sensing (OSEM -> Euler) and actuation (Euler -> coil) matrices, (6, 6)."""
        return self.geometry.sensing_matrix(), self.geometry.actuation_matrix()

    def damped_modes(self, frequencies_hz=None):
        """Number of modes damped: those below ``damped_below_hz`` (all if None)."""
        f = np.asarray(self.model.frequencies_hz() if frequencies_hz is None
                       else frequencies_hz, dtype=float)
        cut = self.damped_below_hz
        return int(f.size if cut is None else np.sum(f < cut))

    def __repr__(self):
        return (f"Suspension({self.name!r}, {self.path}, stages={self.stages}, "
                f"osems={tuple(self.geometry.names)})")


def _resolve_osems(ref, suspension_path):
    p = Path(ref).expanduser()
    cands = [p] if p.is_absolute() else [suspension_path.parent / p]
    if not p.is_absolute():
        try:
            cands.append(config_dir() / p)
        except FileNotFoundError:
            pass
    for c in cands:
        if c.is_file():
            return c.resolve()
    raise ConfigError(f"{suspension_path}: osems: no OSEM layout file {ref!r} (looked for "
                      + ", ".join(str(c) for c in cands) + ")")


def _check_layout(spec, geo, osem_path):
    """The layout against the suspension (module docstring); returns the geometry with
    its stage and suspension-point spacing filled in."""
    from .model import nominal_com_m
    top = spec.stage_names[0]
    stage = geo.stage or top
    if stage != top:
        where = ("a stage of" if stage in spec.stage_names else "not a stage of")
        raise ConfigError(
            f"{osem_path}: stage: the OSEMs are on {stage!r} ({where} {spec.name!r}, "
            f"stages {list(spec.stage_names)}), but the suite senses and damps at the top "
            f"stage {top!r}")
    box = spec.stages[0].box_m
    half = box / 2.0 + OSEM_POSITION_TOL_M
    for name, pos in zip(geo.names, geo.positions):
        out = np.abs(pos) > half
        if np.any(out):
            ax = "xyz"[int(np.argmax(np.abs(pos) - half))]
            i = "xyz".index(ax)
            src = "size_m" if spec.stages[0].size_m is not None else \
                "the uniform box of its mass and inertia"
            raise ConfigError(
                f"{osem_path}: osems.{name}.position_m: {ax} = {pos[i]:.4g} m is outside "
                f"the top stage {top!r} ({ax} edge {box[i]:.4g} m, from {src}; "
                f"|{ax}| <= {box[i] / 2:.4g} m + {OSEM_POSITION_TOL_M:g} m allowed)")
    com = nominal_com_m(spec)[0]
    if geo.suspension_point_given:
        d = np.abs(geo.suspension_point_to_com - com)
        if np.max(d) > SUSPENSION_POINT_TOL_M:
            raise ConfigError(
                f"{osem_path}: suspension_point_to_com_m: {_vec(geo.suspension_point_to_com)}"
                f" m, but the model of {spec.name!r} puts the {top} centre of mass at "
                f"{[round(x, 5) for x in _vec(com)]} m from the suspension point (off by "
                f"{np.max(d):.3g} m; at most {SUSPENSION_POINT_TOL_M:g} m); remove the entry "
                "to take the model's value")
        return geo.replaced(stage=stage)
    return geo.replaced(stage=stage, suspension_point_to_com=com)


def _file_key(p):
    st = Path(p).stat()
    return (str(Path(p).resolve()), st.st_mtime_ns, st.st_size)


@functools.lru_cache(maxsize=16)
def _load_cached(key, osem_key):
    path = Path(key[0])
    spec = load_suspension(path)
    if osem_key is None:
        osem_path = _resolve_osems(spec.osems or DEFAULT_OSEMS, path)
    else:
        osem_path = Path(osem_key[0])
    try:
        with open(osem_path, encoding="utf-8") as fh:
            cfg = yaml.safe_load(fh)
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"{osem_path}: cannot read the OSEM layout: {exc}") from None
    try:
        geo = osem_geometry_from_dict(cfg)
    except ValueError as exc:
        raise ConfigError(f"{osem_path}: {exc}") from None
    geo = _check_layout(spec, geo, osem_path)
    sus = Suspension(path, spec, geo, osem_path.resolve())
    if sus.fitted_from is not None:
        # the file's nominal part must be the suspension the provenance names
        own = sus.nominal_fingerprint(sus.fitted_from_rate_hz)
        if own != sus.fitted_from:
            raise ConfigError(
                f"{path}: provenance.fitted_from.fingerprint: {sus.fitted_from}, but the "
                f"file's nominal suspension (without adjustments) has {own} at "
                f"{sus.fitted_from_rate_hz:g} Hz: its mechanics or OSEM layout were "
                "changed after the fit")
    return sus


def load(suspension=DEFAULT_SUSPENSION, osems=None):
    """Load and check a suspension (cached by file and modification time).

    Parameters
    ----------
    suspension : str, pathlib.Path or Suspension
        A YAML path or a name in ``config/`` (:func:`resolve_path`); a Suspension is
        returned as is.
    osems : str or pathlib.Path, optional
        An OSEM layout file to use instead of the one the suspension names.

    Returns
    -------
    Suspension

    Raises
    ------
    ConfigError
        A missing file, a bad field of either file, or a layout that does not fit the
        suspension (module docstring); the message names the file and the field.
    """
    if isinstance(suspension, Suspension):
        return suspension
    path = resolve_path(suspension)
    osem_key = None
    if osems:
        p = Path(str(osems)).expanduser()
        if not p.is_file():
            p = _resolve_osems(str(osems), path)
        osem_key = _file_key(p)
    return _load_cached(_file_key(path), osem_key)

