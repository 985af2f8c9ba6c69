"""The suite's node parameters file (``config/suite_params.yaml``): the one source of
every node parameter's default, and the check of a user's params file against it.

A node declares each parameter with the value this file gives (so the code holds
descriptions and types, never a second default), and bring-up checks a params file a
user passes before anything starts: a missing safety parameter (output limit, watchdog
thresholds) or an unknown key is an error naming the key, not a silent code default.
"""

import re
from pathlib import Path

import yaml

from quad_msgs_tools.paths import config_path

__all__ = ["SUITE_PARAMS_FILE", "ParamsFileError", "load_params_file", "shipped_defaults",
           "check_params_file", "parameter_descriptor"]

SUITE_PARAMS_FILE = "suite_params.yaml"


class ParamsFileError(ValueError):
    """A params file that cannot be used (with the file, node and key)."""


class _Yaml12Loader(yaml.SafeLoader):
    """PyYAML's safe loader, reading floats as YAML 1.2 (and rcl's parser) do: ``5e-2``
    and ``1e300`` are floats (YAML 1.1 wants a '.' and a signed exponent, so PyYAML reads
    them as strings; bring-up then refused a value every node accepts)."""


_Yaml12Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


def load_params_file(path):
    """``{node_name: {param: value}}`` of a ``ros__parameters`` file.

    Section keys may carry a namespace (``/**/damping``, ``/quad/damping``); the node
    name is the last component.

    Raises
    ------
    ParamsFileError
        Missing or unreadable file, invalid YAML, a section without ``ros__parameters``.
    """
    p = Path(path)
    try:
        with open(p) as f:
            data = yaml.load(f, Loader=_Yaml12Loader)   # noqa: S506 -- a safe loader
    except OSError as exc:
        raise ParamsFileError(f"{p}: cannot read: {exc.strerror or exc}") from None
    except yaml.YAMLError as exc:
        raise ParamsFileError(f"{p}: not valid YAML: {str(exc).splitlines()[0]}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ParamsFileError(f"{p}: top level must be a mapping of node sections")
    out = {}
    for key, section in data.items():
        name = str(key).split("/")[-1]
        if not isinstance(section, dict) or not isinstance(section.get("ros__parameters"), dict):
            raise ParamsFileError(f"{p}: section {key!r} has no ros__parameters mapping")
        out[name] = dict(section["ros__parameters"])
    return out


def shipped_defaults(node_name, names, path=None):
    """Defaults of ``names`` for node ``node_name`` from the shipped params file.

    Parameters
    ----------
    node_name : str
        Section name (``damping``, ``supervisor``, ...).
    names : iterable of str
        Every parameter the node declares with a value.
    path : str or Path, optional
        Default ``config/suite_params.yaml``.

    Returns
    -------
    dict
        ``{name: value}`` for exactly ``names``.

    Raises
    ------
    ParamsFileError
        The section is missing, lacks one of ``names`` or has keys the node does not
        declare (the shipped file and the code must agree).
    """
    path = config_path(path or SUITE_PARAMS_FILE)
    sections = load_params_file(path)
    if node_name not in sections:
        raise ParamsFileError(f"{path}: no section for node {node_name!r}")
    got = sections[node_name]
    names = list(names)
    missing = [n for n in names if n not in got]
    extra = sorted(set(got) - set(names))
    if missing or extra:
        raise ParamsFileError(f"{path}: node {node_name!r}: "
                              + (f"missing {missing}" if missing else "")
                              + ("; " if missing and extra else "")
                              + (f"unknown {extra}" if extra else ""))
    return {n: got[n] for n in names}


def _kind(v):
    """ROS parameter kind of a YAML value (bool, int, float, str or a list of one)."""
    if isinstance(v, list):
        return "list of " + (_kind(v[0]) if v else "any")
    return {bool: "bool", int: "int", float: "float", str: "str"}.get(type(v), type(v).__name__)


def check_params_file(path, declared, required, ranges=None):
    """Check a user's params file against the nodes' parameters.

    Parameters
    ----------
    path : str or Path
    declared : dict
        ``{node_name: {parameter: default}}`` of every parameter the node declares (a
        set of names skips the type check); a value of another ROS type than the default
        is refused (ROS would stop the node at start: ``duration_s: 10`` is an int, not
        a double).
    required : dict
        ``{node_name: set of safety parameters the file must give}`` (for the nodes it
        has a section for, and for every node of ``required`` it must have one).
    ranges : dict, optional
        ``{node_name: {parameter: (lo, hi)}}``: a number outside ``[lo, hi]`` is refused
        (the node's descriptor would refuse it at start, after everything else started).

    Returns
    -------
    list of str
        Warnings (sections for nodes the suite does not run).

    Raises
    ------
    ParamsFileError
        A missing required section or key, or an unknown key under a known node (a
        misspelling such as ``output_limit_N`` would otherwise run at the default).
    """
    sections = load_params_file(path)
    warnings = []
    for node, keys in sections.items():
        if node not in declared:
            warnings.append(f"{path}: section {node!r} is for no node of the suite; ignored")
            continue
        unknown = sorted(set(keys) - set(declared[node]) - {"use_sim_time"})
        if unknown:
            raise ParamsFileError(f"{path}: node {node!r} has no parameter(s) {unknown}")
        if isinstance(declared[node], dict):
            for k, v in keys.items():
                if k not in declared[node]:
                    continue
                want, got = _kind(declared[node][k]), _kind(v)
                # a whole number is taken for a float (node_runtime.accept_integers_for_floats)
                if want != got and not (want.startswith("list") and got == "list of any") \
                        and not (want == "float" and got == "int"):
                    raise ParamsFileError(f"{path}: {node}.{k} must be a {want} (like "
                                          f"{declared[node][k]!r}), got {got} {v!r}")
        for k, (lo, hi) in ((ranges or {}).get(node) or {}).items():
            v = keys.get(k)
            if isinstance(v, (int, float)) and not isinstance(v, bool) and not lo <= v <= hi:
                raise ParamsFileError(f"{path}: {node}.{k} = {v!r} is out of its range "
                                      f"[{lo:g}, {hi:g}]")
    for node, keys in required.items():
        missing = sorted(set(keys) - set(sections.get(node, {})))
        if missing:
            raise ParamsFileError(f"{path}: node {node!r} must set {missing} (safety "
                                  "parameters have no code default)")
    return warnings


def parameter_descriptor(text, read_only, lo_hi=None, choices=None):
    """A ``rcl_interfaces/ParameterDescriptor``: the description, the read-only flag, the
    range ``(lo, hi)`` (an integer range if both are ints, else a floating-point one;
    inclusive) and the allowed values (``additional_constraints``). rclpy's message types
    are imported only when called, so this module stays importable without ROS."""
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
    d = ParameterDescriptor(description=text, read_only=read_only)
    if lo_hi is not None:
        lo, hi = lo_hi
        if isinstance(lo, int) and not isinstance(lo, bool) and isinstance(hi, int):
            d.integer_range = [IntegerRange(from_value=lo, to_value=hi, step=0)]
        else:
            d.floating_point_range = [FloatingPointRange(from_value=float(lo),
                                                         to_value=float(hi), step=0.0)]
    if choices:
        d.additional_constraints = "one of " + ", ".join(choices)
    return d
