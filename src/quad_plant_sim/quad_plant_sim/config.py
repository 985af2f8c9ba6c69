"""Suspension configuration: a typed, validated specification read from YAML.

The YAML file holds one mapping ``suspension`` with the stages (rigid bodies, top to
bottom), the wire / fibre sets that hang each stage from the one above (or from the
suspension point ``SP``), the blade springs at the upper end of a set, the structural
loss and the parameter-perturbation recipe of the robustness test. Every number carries
its unit in its key (``mass_kg``, ``length_m`` ...). See ``config/quad_aligo.yaml``.

Geometry conventions
--------------------
* World axes: x along the beam (L), y transverse (T), z up (V).
* Each stage's body frame has its origin at the stage's centre of mass and, at the
  nominal configuration, the world axes' orientation.
* Wire end points are given in the frame of the body they attach to: the upper end in
  the upper body's frame (for ``SP``: the suspension-point frame, whose origin is the
  point about which ``SP.R, SP.P, SP.Y`` rotate), the lower end in the hung body's frame.
* Vertical positions of the stages are not inputs: they follow from the wire lengths
  (each wire's ``length_m`` is its loaded length in the nominal geometry), unless a set
  gives ``vertical_span_m``, which is then checked against the wire lengths.

Besides the mechanics, a suspension file names what the suite needs to damp it
(docs/suspensions.md): ``osems`` (the OSEM layout file of the top stage, relative to the
suspension file or a name in ``config/``) and ``control`` (``damped_below_hz``: the modes
above it are left undamped; ``noise_limits_at_10hz``: the lowest stage's noise
requirement, default Table I of Strain & Shapiro 2012; ``designs``: the directory of
the suspension's design bundle, relative to the file; ``supervisor``: the supervisor's
thresholds for this suspension, a mapping of setting -> value read and checked by
``quad_damping.nodes.parameters.suspension_supervisor``, kept here as given; ``damping``:
the damping node's safety settings for it, likewise, checked by
``quad_damping.nodes.parameters.suspension_damping``). A stage may give its outer
``size_m`` [x, y, z] (the OSEM positions are checked against it; default: the uniform
box with the stage's mass and inertia).

Bad input raises :class:`ConfigError` whose message starts with the path of the
offending field, e.g. ``stages[1].mass_kg: must be > 0 (got -3.0)``.
"""

from __future__ import annotations

import copy
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import yaml

__all__ = [
    "ConfigError", "StageSpec", "BladeSpec", "WireSetSpec", "PerturbationSpec",
    "ControlSpec", "SuspensionSpec", "load_suspension", "parse_suspension", "SUSPOINT",
    "TABLE_I_LIMITS", "equivalent_box", "FitParameter", "ADJUSTMENT_KINDS",
    "FIT_BOUND_WIDENING", "check_adjustments", "default_fit_parameters",
    "fit_parameter_set", "PROVENANCE_KEYS",
]

#: Name of the suspension point (the cage / isolation table), a moving input.
SUSPOINT = "SP"

_G_DEFAULT = 9.81

#: A stage name is used in channel names (``M0.L``) and frames: a letter, then letters,
#: digits or ``_``.
_NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")

#: Noise limits at 10 Hz of the lowest stage [m/sqrt(Hz) for L, T, V; rad/sqrt(Hz) for
#: R, P, Y]: Table I of Strain & Shapiro (2012) for the aLIGO test mass; roll has no
#: limit of its own there, the other angles' value is used (docs/multimode.md).
TABLE_I_LIMITS = {"L": 1.0e-20, "T": 1.0e-17, "V": 1.0e-17, "R": 1.0e-17, "P": 1.0e-17,
                  "Y": 1.0e-17}


class ConfigError(ValueError):
    """A suspension configuration is malformed or physically impossible.

    The message names the offending field (``stages[2].inertia_kg_m2.xx: ...``).
    """


@dataclass(frozen=True)
class StageSpec:
    """One rigid body of the chain.

    Attributes
    ----------
    name : str
        Stage name (``M0``, ``L1`` ...).
    mass_kg : float
        Mass [kg].
    inertia_kg_m2 : numpy.ndarray, shape (3, 3)
        Inertia tensor about the centre of mass in the body frame [kg m^2]; off-diagonal
        entries are the tensor elements (I_xy = -integral of x y dm).
    """

    name: str
    mass_kg: float
    inertia_kg_m2: np.ndarray
    size_m: np.ndarray | None = None

    @property
    def box_m(self):
        """Outer size [x, y, z] [m]: ``size_m`` if given, else :func:`equivalent_box`."""
        return self.size_m if self.size_m is not None else equivalent_box(
            self.mass_kg, self.inertia_kg_m2)


def equivalent_box(mass_kg, inertia_kg_m2):
    """Edges [x, y, z] [m] of the uniform box with this mass and these principal moments.

    ``I_xx = m (b^2 + c^2) / 12`` etc., so ``a = sqrt(6 (I_yy + I_zz - I_xx) / m)``.

    Parameters
    ----------
    mass_kg : float
    inertia_kg_m2 : array_like, shape (3, 3)
        Only the diagonal is used (body axes).

    Returns
    -------
    numpy.ndarray, shape (3,)
    """
    ix, iy, iz = np.diag(np.asarray(inertia_kg_m2, dtype=float))
    sq = np.array([iy + iz - ix, ix + iz - iy, ix + iy - iz]) * 6.0 / float(mass_kg)
    return np.sqrt(np.maximum(sq, 0.0))


@dataclass(frozen=True)
class BladeSpec:
    """The cantilever blades at the upper end of one wire set.

    Each blade is modelled by a massless tip that moves rigidly with the body the blade
    is mounted on (the set's upper body) except along ``axis`` (in that body's frame),
    along which it is held by a spring of stiffness ``stiffness_n_m``.

    Attributes
    ----------
    tips : tuple of tuple of int
        For each blade tip, the indices (within the set) of the wires it carries.
    stiffness_n_m : tuple of float
        Spring constant of each blade tip along ``axis`` [N/m].
    axis : numpy.ndarray, shape (3,)
        Unit compliance direction of the tips in the mount body's frame.
    """

    tips: tuple
    stiffness_n_m: tuple
    axis: np.ndarray


@dataclass(frozen=True)
class WireSetSpec:
    """A set of identical wires or fibres hanging ``lower`` from ``upper``.

    Attributes
    ----------
    name : str
    upper, lower : str
        Stage names (``upper`` may be ``'SP'``).
    length_m, radius_m, youngs_modulus_pa : float
        Loaded length in the nominal geometry [m], radius [m], Young's modulus [Pa].
    upper_points_m, lower_points_m : numpy.ndarray, shape (count, 3)
        End points [m] in the upper / lower body's frame.
    blades : BladeSpec or None
        Blade springs at the upper end, or None (wire clamped to the upper body).
    vertical_span_m : float or None
        Optional nominal vertical distance between the upper and the lower c.o.m. [m].
    """

    name: str
    upper: str
    lower: str
    length_m: float
    radius_m: float
    youngs_modulus_pa: float
    upper_points_m: np.ndarray
    lower_points_m: np.ndarray
    blades: BladeSpec | None = None
    vertical_span_m: float | None = None

    @property
    def count(self):
        """Number of wires in the set."""
        return int(self.upper_points_m.shape[0])

    @property
    def axial_stiffness_n_m(self):
        """Axial stretch stiffness of one wire, E pi r^2 / l [N/m]."""
        return self.youngs_modulus_pa * np.pi * self.radius_m ** 2 / self.length_m


@dataclass(frozen=True)
class PerturbationSpec:
    """Recipe of the paper's parameter-variation test (Strain & Shapiro 2012, Sec. V).

    Attributes
    ----------
    attachment_planes : tuple of (str, str)
        ``(wire set name, 'upper' | 'lower')``: the planes whose attachment-point z
        coordinates are varied, each point independently.
    z_offset_m : float
        Half-width of the uniform z offset [m].
    inertia_factor : (float, float)
        Range of the factor applied to the roll (Ixx) and pitch (Iyy) moments.
    product_factor : (float, float)
        Range of the factor applied to the pitch-roll product of inertia (Ixy).
    stages : tuple of str
        Stages whose inertias are varied.
    """

    attachment_planes: tuple = ()
    z_offset_m: float = 1e-3
    inertia_factor: tuple = (0.95, 1.05)
    product_factor: tuple = (0.5, 1.5)
    stages: tuple = ()


@dataclass(frozen=True)
class ControlSpec:
    """What the suite needs to damp the suspension (the ``control`` mapping).

    Attributes
    ----------
    damped_below_hz : float or None
        Modes at or above this frequency [Hz] are not damped (the paper leaves the
        quad's two highest undamped); None: the modal design file's ``n_undamped``.
    noise_limits_at_10hz : dict
        Lowest-stage noise limit at 10 Hz per DOF ``L .. Y`` [m or rad /sqrt(Hz)]
        (default :data:`TABLE_I_LIMITS`).
    designs : str or None
        Directory of the suspension's design bundle (relative to the suspension file).
    supervisor : dict
        The supervisor's settings for this suspension (setting -> number, bool, string
        or list), as given: this package does not know the supervisor, which checks them
        (``quad_damping.nodes.parameters.suspension_supervisor``). Empty: none given.
    damping : dict
        The damping node's safety settings for this suspension (setting -> number), as
        given (``quad_damping.nodes.parameters.suspension_damping`` checks them). Empty:
        none given.
    """

    damped_below_hz: float | None = None
    noise_limits_at_10hz: dict = field(default_factory=lambda: dict(TABLE_I_LIMITS))
    designs: str | None = None
    supervisor: dict = field(default_factory=dict)
    damping: dict = field(default_factory=dict)


@dataclass(frozen=True)
class SuspensionSpec:
    """A complete, validated suspension description (see module docstring).

    Attributes
    ----------
    name : str
    gravity_m_s2 : float
    mechanical_q : float
        Quality factor applied to every mode (structural loss, loss angle 1/Q).
    damping_model : str
        ``'modal'`` (Q exactly at every mode) or ``'rayleigh'`` (C = a M + b K, Q at
        the lowest and highest modes, higher between); see ``SuspensionModel.C``.
    stages : tuple of StageSpec
        Top to bottom.
    wire_sets : tuple of WireSetSpec
    perturbation : PerturbationSpec
    source : str
        Where the spec came from (file path or ``'<dict>'``).
    fit_parameters : tuple of FitParameter or None
        The parameters a model fit may adjust (``fit_parameters:``); None: the
        perturbation's set (:func:`default_fit_parameters`).
    adjustments : dict or None
        Fitted assembly adjustments (``adjustments:``, the form of
        :func:`quad_plant_sim.model.apply_adjustments`), applied by ``build_model``
        with the nominal rest lengths; the other fields are the nominal suspension.
    provenance : dict or None
        Where the adjustments came from (``provenance:``; ``fitted_from`` names the
        nominal suspension and its fingerprint).
    """

    name: str
    gravity_m_s2: float
    mechanical_q: float
    stages: tuple
    wire_sets: tuple
    perturbation: PerturbationSpec = field(default_factory=PerturbationSpec)
    source: str = "<dict>"
    damping_model: str = "modal"
    osems: str | None = None
    control: ControlSpec = field(default_factory=ControlSpec)
    fit_parameters: tuple | None = None
    adjustments: dict | None = None
    provenance: dict | None = None

    @property
    def stage_names(self):
        """Stage names, top to bottom."""
        return tuple(s.name for s in self.stages)

    def stage(self, name):
        """The :class:`StageSpec` called ``name``."""
        for s in self.stages:
            if s.name == name:
                return s
        raise KeyError(name)

    def wire_set(self, name):
        """The :class:`WireSetSpec` called ``name``."""
        for w in self.wire_sets:
            if w.name == name:
                return w
        raise KeyError(name)

    def replace_stage(self, name, **changes):
        """A copy with the fields of stage ``name`` replaced."""
        stages = tuple(replace(s, **changes) if s.name == name else s for s in self.stages)
        return replace(self, stages=stages)

    def replace_wire_set(self, name, **changes):
        """A copy with the fields of wire set ``name`` replaced."""
        sets = tuple(replace(w, **changes) if w.name == name else w for w in self.wire_sets)
        return replace(self, wire_sets=sets)


# --------------------------------------------------------------------------- parsing

def _req(d, key, where):
    if not isinstance(d, dict):
        raise ConfigError(f"{where}: expected a mapping, got {type(d).__name__}")
    if key not in d or d[key] is None:
        raise ConfigError(f"{where}.{key}: missing required field")
    return d[key]


def _num(value, where, positive=False, nonneg=False):
    if isinstance(value, str):
        # PyYAML (YAML 1.1) reads exponents without a sign, e.g. 1.0e6, as strings
        try:
            value = float(value)
        except ValueError:
            raise ConfigError(f"{where}: expected a number, got {value!r}") from None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{where}: expected a number, got {value!r}")
    v = float(value)
    if not np.isfinite(v):
        raise ConfigError(f"{where}: must be finite (got {v})")
    if positive and not v > 0:
        raise ConfigError(f"{where}: must be > 0 (got {v})")
    if nonneg and v < 0:
        raise ConfigError(f"{where}: must be >= 0 (got {v})")
    return v


def _points(value, where, count=None):
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{where}: expected a list of [x, y, z] points in m") from None
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ConfigError(f"{where}: expected a list of [x, y, z] points in m, got shape "
                          f"{arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{where}: points must be finite")
    if count is not None and arr.shape[0] != count:
        raise ConfigError(f"{where}: {arr.shape[0]} points given but count is {count}")
    return arr


def _inertia(d, where):
    if not isinstance(d, dict):
        raise ConfigError(f"{where}: expected a mapping with xx, yy, zz [, xy, xz, yz]")
    vals = {}
    for k in ("xx", "yy", "zz"):
        vals[k] = _num(_req(d, k, where), f"{where}.{k}", positive=True)
    for k in ("xy", "xz", "yz"):
        vals[k] = _num(d.get(k, 0.0), f"{where}.{k}")
    unknown = set(d) - {"xx", "yy", "zz", "xy", "xz", "yz"}
    if unknown:
        raise ConfigError(f"{where}: unknown entries {sorted(unknown)}")
    inertia = np.array([[vals["xx"], vals["xy"], vals["xz"]],
                        [vals["xy"], vals["yy"], vals["yz"]],
                        [vals["xz"], vals["yz"], vals["zz"]]])
    principal = np.linalg.eigvalsh(inertia)
    if principal[0] <= 0:
        raise ConfigError(f"{where}: inertia tensor is not positive definite "
                          f"(principal moments {principal})")
    a, b, c = principal
    if a + b < c * (1 - 1e-9):
        raise ConfigError(f"{where}: principal moments {principal} violate the triangle "
                          "inequality (no real mass distribution has them)")
    return inertia


def _blades(d, where, ws_count, lower_mass):
    if not isinstance(d, dict):
        raise ConfigError(f"{where}: expected a mapping")
    tips_raw = _req(d, "tips", where)
    if not isinstance(tips_raw, list) or not tips_raw:
        raise ConfigError(f"{where}.tips: expected a non-empty list of wire-index lists")
    tips = []
    seen = set()
    for i, t in enumerate(tips_raw):
        if not isinstance(t, list) or not t or not all(isinstance(j, int) and
                                                       not isinstance(j, bool) for j in t):
            raise ConfigError(f"{where}.tips[{i}]: expected a list of wire indices")
        for j in t:
            if not 0 <= j < ws_count:
                raise ConfigError(f"{where}.tips[{i}]: wire index {j} out of range "
                                  f"0..{ws_count - 1}")
            if j in seen:
                raise ConfigError(f"{where}.tips[{i}]: wire {j} hangs from two blade tips")
            seen.add(j)
        tips.append(tuple(t))
    n_tips = len(tips)
    if ("stiffness_n_m" in d) == ("uncoupled_frequency_hz" in d):
        raise ConfigError(f"{where}: give exactly one of stiffness_n_m or "
                          "uncoupled_frequency_hz")
    if "stiffness_n_m" in d:
        k = _num(d["stiffness_n_m"], f"{where}.stiffness_n_m", positive=True)
    else:
        f = _num(d["uncoupled_frequency_hz"], f"{where}.uncoupled_frequency_hz",
                 positive=True)
        # Rule of the 2005 model (quad-parameters.md): the blades of a set share the
        # hung stage's own mass at the uncoupled blade frequency.
        k = lower_mass * (2 * np.pi * f) ** 2 / n_tips
    axis = np.array(d.get("axis", [0.0, 0.0, 1.0]), dtype=float)
    if axis.shape != (3,) or not np.all(np.isfinite(axis)) or np.linalg.norm(axis) == 0:
        raise ConfigError(f"{where}.axis: expected a non-zero [x, y, z] direction")
    unknown = set(d) - {"tips", "stiffness_n_m", "uncoupled_frequency_hz", "axis"}
    if unknown:
        raise ConfigError(f"{where}: unknown entries {sorted(unknown)}")
    return BladeSpec(tips=tuple(tips), stiffness_n_m=(k,) * n_tips,
                     axis=axis / np.linalg.norm(axis))


def parse_suspension(data, source="<dict>"):
    """Build a validated :class:`SuspensionSpec` from a parsed YAML document.

    Parameters
    ----------
    data : dict
        The document; the suspension is under key ``suspension`` (or is the document).
    source : str
        Used in messages and kept in the spec.

    Returns
    -------
    SuspensionSpec

    Raises
    ------
    ConfigError
        Naming the offending field.
    """
    if isinstance(data, dict) and "suspension" in data:
        data = data["suspension"]
    if not isinstance(data, dict):
        raise ConfigError("suspension: expected a mapping")
    name = str(data.get("name", "suspension"))
    g = _num(data.get("gravity_m_s2", _G_DEFAULT), "gravity_m_s2", positive=True)

    loss = data.get("loss", {"mechanical_q": 1e6})
    if not isinstance(loss, dict):
        raise ConfigError("loss: expected a mapping with mechanical_q or loss_angle")
    if ("mechanical_q" in loss) == ("loss_angle" in loss):
        raise ConfigError("loss: give exactly one of mechanical_q or loss_angle")
    if "mechanical_q" in loss:
        q = _num(loss["mechanical_q"], "loss.mechanical_q", positive=True)
    else:
        q = 1.0 / _num(loss["loss_angle"], "loss.loss_angle", positive=True)
    if q < 0.5:
        raise ConfigError(f"loss: mechanical Q {q} < 0.5 is over-damped; structural loss "
                          "expects Q >> 1")
    damping_model = str(loss.get("model", "modal"))
    if damping_model not in ("modal", "rayleigh"):
        raise ConfigError(f"loss.model: expected 'modal' or 'rayleigh', got "
                          f"{damping_model!r}")
    unknown = set(loss) - {"mechanical_q", "loss_angle", "model"}
    if unknown:
        raise ConfigError(f"loss: unknown entries {sorted(unknown)}")

    stages_raw = _req(data, "stages", "suspension")
    if not isinstance(stages_raw, list) or not stages_raw:
        raise ConfigError("stages: expected a non-empty list")
    stages = []
    for i, s in enumerate(stages_raw):
        w = f"stages[{i}]"
        sname = str(_req(s, "name", w))
        if sname == SUSPOINT or sname in [x.name for x in stages]:
            raise ConfigError(f"{w}.name: {sname!r} is reserved or used twice")
        if not _NAME_RE.match(sname):
            raise ConfigError(f"{w}.name: {sname!r} is not a valid stage name (a letter, then "
                              "letters, digits or '_'; it is used in channel names)")
        mass = _num(_req(s, "mass_kg", w), f"{w}.mass_kg", positive=True)
        inertia = _inertia(_req(s, "inertia_kg_m2", w), f"{w}.inertia_kg_m2")
        size = None
        if s.get("size_m") is not None:
            raw = s["size_m"]
            if not isinstance(raw, list) or len(raw) != 3:
                raise ConfigError(f"{w}.size_m: expected [x, y, z] edges in m")
            size = np.array([_num(v, f"{w}.size_m[{j}]", positive=True)
                             for j, v in enumerate(raw)])
        unknown = set(s) - {"name", "mass_kg", "inertia_kg_m2", "size_m"}
        if unknown:
            raise ConfigError(f"{w}: unknown entries {sorted(unknown)}")
        stages.append(StageSpec(sname, mass, inertia, size))
    names = [s.name for s in stages]

    sets_raw = _req(data, "wire_sets", "suspension")
    if not isinstance(sets_raw, list) or not sets_raw:
        raise ConfigError("wire_sets: expected a non-empty list")
    sets = []
    hung = set()
    for i, ws in enumerate(sets_raw):
        w = f"wire_sets[{i}]"
        upper = str(_req(ws, "upper", w))
        lower = str(_req(ws, "lower", w))
        if lower not in names:
            raise ConfigError(f"{w}.lower: unknown stage {lower!r} (stages: {names})")
        if upper != SUSPOINT and upper not in names:
            raise ConfigError(f"{w}.upper: unknown stage {upper!r} (stages: {names} or SP)")
        if upper != SUSPOINT and names.index(upper) >= names.index(lower):
            raise ConfigError(f"{w}.upper: {upper!r} must be a stage above {lower!r} "
                              "(stages are listed top to bottom)")
        wname = str(ws.get("name", f"{upper}-{lower}"))
        count = _req(ws, "count", w)
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise ConfigError(f"{w}.count: expected a positive integer, got {count!r}")
        length = _num(_req(ws, "length_m", w), f"{w}.length_m", positive=True)
        radius = _num(_req(ws, "radius_m", w), f"{w}.radius_m", positive=True)
        young = _num(_req(ws, "youngs_modulus_pa", w), f"{w}.youngs_modulus_pa",
                     positive=True)
        up = _points(_req(ws, "upper_points_m", w), f"{w}.upper_points_m", count)
        lo = _points(_req(ws, "lower_points_m", w), f"{w}.lower_points_m", count)
        blades = None
        if ws.get("blades") is not None:
            blades = _blades(ws["blades"], f"{w}.blades", count,
                             stages[names.index(lower)].mass_kg)
        span = ws.get("vertical_span_m")
        if span is not None:
            span = _num(span, f"{w}.vertical_span_m", positive=True)
        unknown = set(ws) - {"name", "upper", "lower", "count", "length_m", "radius_m",
                             "youngs_modulus_pa", "upper_points_m", "lower_points_m",
                             "blades", "vertical_span_m"}
        if unknown:
            raise ConfigError(f"{w}: unknown entries {sorted(unknown)}")
        sets.append(WireSetSpec(wname, upper, lower, length, radius, young, up, lo,
                                blades, span))
        hung.add(lower)
    for i, n in enumerate(names):
        if n not in hung:
            raise ConfigError(f"stages[{i}] ({n}): no wire set hangs this stage")
    if len({s.name for s in sets}) != len(sets):
        raise ConfigError("wire_sets: names must be unique")

    pert = _perturbation(data.get("perturbation"), sets, names)
    osems = data.get("osems")
    if osems is not None and (not isinstance(osems, str) or not osems):
        raise ConfigError(f"osems: expected the name or path of an OSEM layout file, got "
                          f"{osems!r}")
    control = _control(data.get("control"))
    unknown = set(data) - {"name", "gravity_m_s2", "loss", "stages", "wire_sets",
                           "perturbation", "osems", "control", "fit_parameters",
                           "adjustments", "provenance"}
    if unknown:
        raise ConfigError(f"suspension: unknown entries {sorted(unknown)}")
    spec = SuspensionSpec(name, g, q, tuple(stages), tuple(sets), pert, str(source),
                          damping_model, osems, control)
    check_geometry(spec)
    if data.get("fit_parameters") is not None:
        spec = replace(spec, fit_parameters=_fit_parameters(data["fit_parameters"], spec))
    if data.get("adjustments") is not None:
        spec = replace(spec, adjustments=check_adjustments(data["adjustments"], spec,
                                                           where="adjustments"))
    if data.get("provenance") is not None:
        if spec.adjustments is None:
            raise ConfigError("provenance: given without adjustments (a fitted file "
                              "carries both)")
        spec = replace(spec, provenance=_provenance(data["provenance"]))
    return spec


def _control(d):
    if d is None:
        return ControlSpec()
    w = "control"
    if not isinstance(d, dict):
        raise ConfigError(f"{w}: expected a mapping")
    unknown = set(d) - {"damped_below_hz", "noise_limits_at_10hz", "designs", "supervisor",
                     "damping"}
    if unknown:
        raise ConfigError(f"{w}: unknown entries {sorted(unknown)}")
    cut = d.get("damped_below_hz")
    if cut is not None:
        cut = _num(cut, f"{w}.damped_below_hz", positive=True)
    limits = dict(TABLE_I_LIMITS)
    raw = d.get("noise_limits_at_10hz")
    if raw is not None:
        if not isinstance(raw, dict):
            raise ConfigError(f"{w}.noise_limits_at_10hz: expected a mapping DOF -> limit")
        bad = set(raw) - set(TABLE_I_LIMITS)
        if bad:
            raise ConfigError(f"{w}.noise_limits_at_10hz: unknown DOFs {sorted(bad)} "
                              f"(valid: {', '.join(TABLE_I_LIMITS)})")
        for k, v in raw.items():
            limits[k] = _num(v, f"{w}.noise_limits_at_10hz.{k}", positive=True)
    designs = d.get("designs")
    if designs is not None and (not isinstance(designs, str) or not designs):
        raise ConfigError(f"{w}.designs: expected a directory (relative to this file)")
    sup = d.get("supervisor") or {}
    if not isinstance(sup, dict) or not all(isinstance(k, str) for k in sup):
        raise ConfigError(f"{w}.supervisor: expected a mapping of supervisor setting -> value")
    damp = d.get("damping") or {}
    if not isinstance(damp, dict) or not all(isinstance(k, str) for k in damp):
        raise ConfigError(f"{w}.damping: expected a mapping of damping setting -> value")
    return ControlSpec(cut, limits, designs, dict(sup), dict(damp))


def _perturbation(d, sets, names):
    if d is None:
        return PerturbationSpec(stages=tuple(names))
    w = "perturbation"
    if not isinstance(d, dict):
        raise ConfigError(f"{w}: expected a mapping")
    planes = []
    set_names = [s.name for s in sets]
    for i, p in enumerate(d.get("attachment_planes", [])):
        pw = f"{w}.attachment_planes[{i}]"
        sname = str(_req(p, "wire_set", pw))
        end = str(_req(p, "end", pw))
        if sname not in set_names:
            raise ConfigError(f"{pw}.wire_set: unknown wire set {sname!r} ({set_names})")
        if end not in ("upper", "lower"):
            raise ConfigError(f"{pw}.end: expected 'upper' or 'lower', got {end!r}")
        planes.append((sname, end))
    z = _num(d.get("z_offset_m", 1e-3), f"{w}.z_offset_m", nonneg=True)

    def _range(key, default):
        r = d.get(key, list(default))
        if (not isinstance(r, list) or len(r) != 2):
            raise ConfigError(f"{w}.{key}: expected [low, high]")
        lo = _num(r[0], f"{w}.{key}[0]", positive=True)
        hi = _num(r[1], f"{w}.{key}[1]", positive=True)
        if hi < lo:
            raise ConfigError(f"{w}.{key}: low {lo} > high {hi}")
        return (lo, hi)

    stages = tuple(d.get("stages", names))
    for s in stages:
        if s not in names:
            raise ConfigError(f"{w}.stages: unknown stage {s!r}")
    return PerturbationSpec(tuple(planes), z, _range("inertia_factor", (0.95, 1.05)),
                            _range("product_factor", (0.5, 1.5)), stages)


def check_geometry(spec):
    """Check that every wire can span its ends (raises :class:`ConfigError`).

    A wire shorter than the horizontal distance between its end points cannot hang;
    with ``vertical_span_m`` given, each wire must also fit the stated c.o.m. spacing to
    within 0.5 mm (a longer wire would be slack, a shorter one could not reach).
    """
    for i, ws in enumerate(spec.wire_sets):
        w = f"wire_sets[{i}]"
        horiz = np.hypot(*(ws.upper_points_m[:, :2] - ws.lower_points_m[:, :2]).T)
        bad = np.nonzero(horiz >= ws.length_m)[0]
        if bad.size:
            raise ConfigError(
                f"{w}.length_m: {ws.length_m} m is shorter than the {horiz[bad[0]]:.4f} m "
                f"horizontal span of wire {bad[0]}; it cannot hang")
        if ws.vertical_span_m is not None:
            dz = ws.vertical_span_m + ws.upper_points_m[:, 2] - ws.lower_points_m[:, 2]
            if np.any(dz <= 0):
                raise ConfigError(f"{w}.vertical_span_m: {ws.vertical_span_m} m puts the "
                                  "lower end above the upper end")
            dist = np.hypot(horiz, dz)
            tol = 5e-4
            if np.any(ws.length_m > dist + tol):
                j = int(np.argmax(ws.length_m - dist))
                raise ConfigError(
                    f"{w}.length_m: {ws.length_m} m is longer than the {dist[j]:.4f} m "
                    f"space it spans (wire {j}, vertical_span_m {ws.vertical_span_m}); "
                    "it would be slack")
            if np.any(ws.length_m < dist - tol):
                j = int(np.argmin(ws.length_m - dist))
                raise ConfigError(
                    f"{w}.length_m: {ws.length_m} m is shorter than the {dist[j]:.4f} m "
                    f"space it spans (wire {j}, vertical_span_m {ws.vertical_span_m})")


def load_suspension(path_or_name="quad_aligo.yaml"):
    """Load and validate a suspension from YAML.

    Parameters
    ----------
    path_or_name : str or pathlib.Path
        A file path, or the name of a file in the suite's ``config/`` directory.

    Returns
    -------
    SuspensionSpec

    Raises
    ------
    ConfigError
        Unreadable file, YAML syntax error, or a bad field (named in the message).
    """
    from quad_msgs_tools.paths import config_path
    p = Path(path_or_name)
    if not p.is_file():
        try:
            p = config_path(str(path_or_name))
        except FileNotFoundError as exc:
            raise ConfigError(f"{path_or_name}: {exc}") from None
    if not p.is_file():
        raise ConfigError(f"{path_or_name}: no such configuration file")
    try:
        with open(p, encoding="utf-8") as fh:
            data = yaml.safe_load(fh)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{p}: not valid YAML: {exc}") from None
    return parse_suspension(copy.deepcopy(data), source=str(p))


# --------------------------------------------------------------- fit and adjustments

#: The kinds of assembly adjustment, with the unit of their values and the nominal
#: (no-adjustment) value: plane z offsets [m], inertia factors and blade frequency
#: factors [1].
ADJUSTMENT_KINDS = {"z_offsets_m": 0.0, "inertia_factors": 1.0,
                    "blade_frequency_factors": 1.0}
_INERTIA_KEYS = ("roll", "pitch", "product")

#: The default fit bounds are the perturbation's ranges widened by this factor about
#: the nominal value: a real build may be outside the paper's tolerances (the fit must
#: be able to say so instead of stopping on a bound), but not by much more, and a 2x
#: wider z range (+-2 mm about d = 1 mm) still leaves every plane's pitch stable.
#: Design choice.
FIT_BOUND_WIDENING = 2.0


@dataclass(frozen=True)
class FitParameter:
    """One parameter a model fit may adjust.

    Attributes
    ----------
    name : str
        ``"z_offsets_m.SET.END"``, ``"inertia_factors.STAGE.roll|pitch|product"`` or
        ``"blade_frequency_factors.SET"``.
    lower, upper : float
        Bounds [m for z offsets, 1 for factors].
    nominal : float
        The value of the nominal suspension (0 for offsets, 1 for factors).
    prior_width : float
        Width (one sigma) of the weak prior toward ``nominal`` [same unit]: a quarter
        of the bound span, i.e. the perturbation's half-range for the default bounds.
    """

    name: str
    lower: float
    upper: float
    nominal: float
    prior_width: float

    @property
    def kind(self):
        """The adjustment kind (first part of the name)."""
        return self.name.split(".", 1)[0]


def _parameter(name, lo, hi, where):
    kind = name.split(".", 1)[0]
    nominal = ADJUSTMENT_KINDS[kind]
    if not lo < hi:
        raise ConfigError(f"{where}: low {lo} must be < high {hi}")
    if not lo <= nominal <= hi:
        raise ConfigError(f"{where}: bounds [{lo}, {hi}] exclude the nominal value "
                          f"{nominal}")
    if kind != "z_offsets_m" and lo < 0:
        raise ConfigError(f"{where}: a factor's bounds must be >= 0 (got {lo})")
    return FitParameter(name, float(lo), float(hi), nominal, (hi - lo) / 4.0)


def default_fit_parameters(spec):
    """The paper's assembly-error set from ``spec.perturbation``, bounds widened by
    :data:`FIT_BOUND_WIDENING` about nominal (tuple of :class:`FitParameter`)."""
    p = spec.perturbation
    w = FIT_BOUND_WIDENING
    out = []
    for set_name, end in p.attachment_planes:
        z = w * p.z_offset_m
        if z > 0:
            out.append(_parameter(f"z_offsets_m.{set_name}.{end}", -z, z, "perturbation"))
    for stage in p.stages:
        for key, rng in (("roll", p.inertia_factor), ("pitch", p.inertia_factor),
                         ("product", p.product_factor)):
            half = w * max(abs(rng[0] - 1.0), abs(rng[1] - 1.0))
            if half > 0:
                out.append(_parameter(f"inertia_factors.{stage}.{key}",
                                      max(0.0, 1.0 - half), 1.0 + half, "perturbation"))
    return tuple(out)


def fit_parameter_set(spec):
    """``spec.fit_parameters`` or, when the file gives none, :func:`default_fit_parameters`."""
    return spec.fit_parameters if spec.fit_parameters is not None else \
        default_fit_parameters(spec)


def _bounds(r, where):
    if not isinstance(r, list) or len(r) != 2:
        raise ConfigError(f"{where}: expected bounds [low, high]")
    return _num(r[0], f"{where}[0]"), _num(r[1], f"{where}[1]")


def _fit_parameters(d, spec):
    w = "fit_parameters"
    if not isinstance(d, dict):
        raise ConfigError(f"{w}: expected a mapping of z_offsets_m, inertia_factors, "
                          "blade_frequency_factors")
    _check_kinds(d, w)
    out = []
    for plane, r in _mapping(d.get("z_offsets_m"), f"{w}.z_offsets_m").items():
        _check_plane(plane, spec, f"{w}.z_offsets_m")
        lo, hi = _bounds(r, f"{w}.z_offsets_m.{plane}")
        out.append(_parameter(f"z_offsets_m.{plane}", lo, hi, f"{w}.z_offsets_m.{plane}"))
    for stage, facs in _mapping(d.get("inertia_factors"), f"{w}.inertia_factors").items():
        sw = f"{w}.inertia_factors.{stage}"
        _check_stage(stage, spec, f"{w}.inertia_factors")
        for key, r in _mapping(facs, sw).items():
            if key not in _INERTIA_KEYS:
                raise ConfigError(f"{sw}.{key}: unknown factor (valid: "
                                  f"{', '.join(_INERTIA_KEYS)})")
            lo, hi = _bounds(r, f"{sw}.{key}")
            out.append(_parameter(f"inertia_factors.{stage}.{key}", lo, hi, f"{sw}.{key}"))
    for set_name, r in _mapping(d.get("blade_frequency_factors"),
                                f"{w}.blade_frequency_factors").items():
        bw = f"{w}.blade_frequency_factors.{set_name}"
        _check_blade_set(set_name, spec, f"{w}.blade_frequency_factors")
        lo, hi = _bounds(r, bw)
        out.append(_parameter(f"blade_frequency_factors.{set_name}", lo, hi, bw))
    if not out:
        raise ConfigError(f"{w}: no parameters given")
    return tuple(out)


def _mapping(d, where):
    if d is None:
        return {}
    if not isinstance(d, dict):
        raise ConfigError(f"{where}: expected a mapping")
    return d


def _check_kinds(d, where):
    unknown = set(d) - set(ADJUSTMENT_KINDS)
    if unknown:
        raise ConfigError(f"{where}: unknown entries {sorted(unknown)} (valid: "
                          f"{', '.join(ADJUSTMENT_KINDS)})")


def _check_plane(plane, spec, where):
    set_name, _, end = str(plane).rpartition(".")
    names = [ws.name for ws in spec.wire_sets]
    if set_name not in names or end not in ("upper", "lower"):
        raise ConfigError(f"{where}.{plane}: not an attachment plane 'SET.upper' or "
                          f"'SET.lower' (wire sets: {names})")


def _check_stage(stage, spec, where):
    if stage not in spec.stage_names:
        raise ConfigError(f"{where}.{stage}: unknown stage (stages: "
                          f"{list(spec.stage_names)})")


def _check_blade_set(set_name, spec, where):
    names = [ws.name for ws in spec.wire_sets if ws.blades is not None]
    if set_name not in names:
        raise ConfigError(f"{where}.{set_name}: not a wire set with blades ({names})")


def check_adjustments(values, spec, where="adjustments"):
    """Validate an adjustments mapping against ``spec`` (raises :class:`ConfigError`
    naming the field); returns a plain copy with float values."""
    if not isinstance(values, dict):
        raise ConfigError(f"{where}: expected a mapping of z_offsets_m, inertia_factors, "
                          "blade_frequency_factors")
    _check_kinds(values, where)
    out = {}
    z = _mapping(values.get("z_offsets_m"), f"{where}.z_offsets_m")
    if z:
        out["z_offsets_m"] = {}
        for plane, v in z.items():
            _check_plane(plane, spec, f"{where}.z_offsets_m")
            out["z_offsets_m"][str(plane)] = _num(v, f"{where}.z_offsets_m.{plane}")
    inert = _mapping(values.get("inertia_factors"), f"{where}.inertia_factors")
    if inert:
        out["inertia_factors"] = {}
        for stage, facs in inert.items():
            sw = f"{where}.inertia_factors.{stage}"
            _check_stage(stage, spec, f"{where}.inertia_factors")
            facs = _mapping(facs, sw)
            bad = set(facs) - set(_INERTIA_KEYS)
            if bad:
                raise ConfigError(f"{sw}: unknown factors {sorted(bad)} (valid: "
                                  f"{', '.join(_INERTIA_KEYS)})")
            out["inertia_factors"][str(stage)] = {
                k: _num(v, f"{sw}.{k}", nonneg=(k == "product"), positive=(k != "product"))
                for k, v in facs.items()}
    blades = _mapping(values.get("blade_frequency_factors"),
                      f"{where}.blade_frequency_factors")
    if blades:
        out["blade_frequency_factors"] = {}
        for set_name, v in blades.items():
            _check_blade_set(set_name, spec, f"{where}.blade_frequency_factors")
            out["blade_frequency_factors"][str(set_name)] = _num(
                v, f"{where}.blade_frequency_factors.{set_name}", positive=True)
    return out


_FINGERPRINT_RE = re.compile(r"^sha256:[0-9a-f]{16}$")
#: Keys a fitted file's ``provenance`` may carry (a typo is an error, not lost).
PROVENANCE_KEYS = ("fitted_from", "bag", "date", "tool", "method", "residual_rms",
                   "condition_number", "stderr", "notes")


def _provenance(d):
    w = "provenance"
    if not isinstance(d, dict):
        raise ConfigError(f"{w}: expected a mapping")
    unknown = set(d) - set(PROVENANCE_KEYS)
    if unknown:
        raise ConfigError(f"{w}: unknown entries {sorted(unknown)} (valid: "
                          f"{', '.join(PROVENANCE_KEYS)})")
    src = _req(d, "fitted_from", w)
    if not isinstance(src, dict):
        raise ConfigError(f"{w}.fitted_from: expected a mapping with suspension, "
                          "fingerprint, sample_rate_hz")
    bad = set(src) - {"suspension", "fingerprint", "sample_rate_hz"}
    if bad:
        raise ConfigError(f"{w}.fitted_from: unknown entries {sorted(bad)}")
    fp = str(_req(src, "fingerprint", f"{w}.fitted_from"))
    if not _FINGERPRINT_RE.match(fp):
        raise ConfigError(f"{w}.fitted_from.fingerprint: expected 'sha256:<16 hex>', "
                          f"got {fp!r}")
    out = dict(d)
    out["fitted_from"] = {
        "suspension": str(_req(src, "suspension", f"{w}.fitted_from")),
        "fingerprint": fp,
        "sample_rate_hz": _num(_req(src, "sample_rate_hz", f"{w}.fitted_from"),
                               f"{w}.fitted_from.sample_rate_hz", positive=True)}
    for key in ("residual_rms", "condition_number"):
        if d.get(key) is not None:
            out[key] = _num(d[key], f"{w}.{key}", nonneg=True)
    for key in ("bag", "date", "tool", "method", "notes"):
        if d.get(key) is not None and not isinstance(d[key], str):
            out[key] = str(d[key])
    if d.get("stderr") is not None and not isinstance(d["stderr"], dict):
        raise ConfigError(f"{w}.stderr: expected a mapping parameter -> standard error")
    return out
