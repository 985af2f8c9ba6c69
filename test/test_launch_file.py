"""What the XML launch file sets, resolved and typed the way ``ros2 launch`` does (issue 13).

``ros2 launch`` cannot run here: the PyPI wheels the suite's ROS 2 comes from include no
launch, launch_ros or launch_xml. So this test reads ``quad_suite.launch.xml``
with ``xml.etree`` and resolves each ``<param value>`` itself: the substitutions the file
uses (``$(var x)``, ``$(eval 'expr')``, ``$(find-pkg-share p)``, ``\\`` escapes inside
quotes), the ``<let>`` values, and launch's typing (a value is read as YAML, one holding a
substitution after substituting). Each value is then checked against the type its node
declares: a double given an integer stops a node at start with
InvalidParameterTypeException. The issue's three traps are checked by name:
``use_sim_time`` in realtime, the recorder's ``//h1/etmx``, and ``duration_s:=10``.
What it cannot check is ``ros2 launch`` itself: on a full ROS install, launching these
cases is the test still to add.
"""

import ast
import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

from quad_msgs_tools.paths import PACKAGE as CONFIG_PACKAGE

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / "src" / "quad_damping" / "launch" / "quad_suite.launch.xml"
SHARE = "/opt/ros/jazzy/share"          # stands for any install prefix
#: A valid absolute ROS namespace (rcl's rules: tokens of [A-Za-z0-9_], not starting with
#: a digit, no '//' and no trailing '/').
ROS_NAMESPACE = re.compile(r"^(/[A-Za-z_][A-Za-z0-9_]*)+$")


# ---------------------------------------------------- substitutions, as launch reads them
class _Resolver:
    """Performs the launch substitutions of one attribute value.

    Parameters
    ----------
    env : dict
        Launch configurations (arguments and ``<let>`` values) by name.
    """

    def __init__(self, env):
        self.env = env
        self.used = False

    def resolve(self, text):
        """``(value, had_substitution)`` of ``text``."""
        self.used = False
        out, i = self._fragments(text, 0, "")
        assert i == len(text), f"unbalanced quotes or parentheses in {text!r}"
        return out, self.used

    def _fragments(self, s, i, stop):
        out = []
        while i < len(s) and s[i] not in stop:
            if s.startswith("$(", i):
                value, i = self._substitution(s, i)
                out.append(value)
            elif s[i] == "\\" and i + 1 < len(s):
                out.append(s[i + 1])          # launch's escape: \x stands for x
                i += 2
            else:
                out.append(s[i])
                i += 1
        return "".join(out), i

    def _substitution(self, s, i):
        m = re.compile(r"[A-Za-z][A-Za-z0-9_-]*").match(s, i + 2)
        assert m, f"no substitution name at {s[i:]!r}"
        name, i, args = m.group(), m.end(), []
        while i < len(s) and s[i] == " ":
            quote = s[i + 1] if i + 1 < len(s) and s[i + 1] in "'\"" else None
            if quote:
                value, i = self._fragments(s, i + 2, quote)
                assert i < len(s), f"unclosed {quote} in {s!r}"
                i += 1
            else:
                value, i = self._fragments(s, i + 1, " )")
            args.append(value)
        assert i < len(s) and s[i] == ")", f"unclosed $( in {s!r}"
        self.used = True
        return self._perform(name, args), i + 1

    def _perform(self, name, args):
        if name == "var":
            assert args[0] in self.env, f"$(var {args[0]}) is neither an <arg> nor a <let>"
            return self.env[args[0]]
        if name == "eval":                # launch's PythonExpression: math's names in scope
            return str(eval(args[0], {}, {**vars(math), "math": math}))  # noqa: S307
        if name == "find-pkg-share":
            return f"{SHARE}/{args[0]}"
        raise AssertionError(f"substitution $({name} ...) not understood by this test")


def _param_value(raw, env):
    """The value a node receives for ``<param value="raw">``.

    launch_xml reads the attribute as YAML (kept a string if that fails); one that holds
    substitutions is substituted first and then read as YAML (launch's coerce_to_type
    without a type), which must give a parameter type.
    """
    text, substituted = _Resolver(env).resolve(raw)
    if not substituted:
        try:
            return yaml.safe_load(raw)
        except yaml.YAMLError:
            return raw
    value = yaml.safe_load(text) if text else text
    assert isinstance(value, (bool, int, float, str, list)), f"{raw!r} -> {text!r} -> {value!r}"
    return value


def _ros_type(value):
    if isinstance(value, (list, tuple)) or value is list:
        return "array"
    return {bool: "bool", int: "integer", float: "double", str: "string"}[type(value)]


# ------------------------------------------------------------- the launch file, resolved
def _launch(overrides=None):
    """``(env, {node name: {param: value}}, {node name: [params files]}, namespace)``."""
    root = ET.parse(LAUNCH).getroot()
    env, overrides = {}, overrides or {}
    for a in root.iter("arg"):            # a default may hold substitutions too
        env[a.get("name")] = overrides.get(a.get("name"),
                                           _Resolver(env).resolve(a.get("default"))[0])
    env.update(overrides)
    for let in root.iter("let"):          # in document order, as launch executes them
        env[let.get("name")] = _Resolver(env).resolve(let.get("value"))[0]
    (push,) = root.iter("push-ros-namespace")
    namespace = _Resolver(env).resolve(push.get("namespace"))[0]
    params, files = {}, {}
    for node in root.iter("node"):
        name = node.get("name")
        params[name], files[name] = {}, []
        for p in node.iter("param"):
            if p.get("from") is not None:
                files[name].append(_Resolver(env).resolve(p.get("from"))[0])
            else:
                params[name][p.get("name")] = _param_value(p.get("value"), env)
    return env, params, files, namespace


def _recorder_declared():
    """{param: default} of the recorder's ``declare_parameter`` calls (read, not run)."""
    from quad_msgs_tools import recorder_node
    out = {}
    for call in ast.walk(ast.parse(Path(recorder_node.__file__).read_text())):
        if (isinstance(call, ast.Call) and getattr(call.func, "attr", "") == "declare_parameter"
                and isinstance(call.args[0], ast.Constant)):
            default = call.args[1]
            out[call.args[0].value] = ("" if isinstance(default, ast.JoinedStr) else
                                       eval(compile(ast.Expression(default), "<default>", "eval"),
                                            vars(recorder_node)))  # noqa: S307
    return out


def _declared():
    """{node name: {param: default}}: the nodes' own tables (their declared types)."""
    from quad_plant_sim.sim_params import READ_ONLY, RUNTIME
    from quad_damping.nodes.parameters import DAMPING_DEFAULTS, SUPERVISOR_DEFAULTS
    sim = {n: d for n, (d, _) in {**READ_ONLY, **RUNTIME}.items()}
    return {"sim": sim, "damping": dict(DAMPING_DEFAULTS),
            "supervisor": dict(SUPERVISOR_DEFAULTS), "recorder": _recorder_declared()}


#: The values of the issue's three traps, and further spellings that must work too.
CASES = [
    {},
    {"namespace": "/h1/etmx", "duration_s": "10", "mode": "realtime"},
    {"namespace": "h1/etmx", "duration_s": "10.5", "mode": "lockstep"},
    {"namespace": "/quad"},
    {"namespace": "/h1/etmx/", "law": "off", "bag_path": "2024"},
]


@pytest.mark.parametrize("case", CASES, ids=lambda c: ",".join(f"{k}={v}" for k, v in c.items())
                         or "defaults")
def test_every_param_the_launch_sets_has_the_declared_type(case):
    declared = _declared()
    _, params, _, _ = _launch(case)
    assert set(params) == set(declared), set(params) ^ set(declared)
    for node, values in params.items():
        for name, value in values.items():
            want = False if name == "use_sim_time" else declared[node].get(name)
            assert want is not None, f"{node} declares no parameter {name!r}"
            assert _ros_type(value) == _ros_type(want), (
                f"{node}.{name} = {value!r} ({_ros_type(value)}), the node declares a "
                f"{_ros_type(want)} (default {want!r}); case {case}")


def test_params_files_types_match_the_nodes():
    declared = _declared()
    _, _, files, _ = _launch()
    suite = yaml.safe_load((ROOT / "config" / "suite_params.yaml").read_text())
    for node, paths in files.items():
        # the default points into the package that installs config/ (quad_msgs_tools.paths)
        assert paths == [f"{SHARE}/{CONFIG_PACKAGE}/config/suite_params.yaml"], paths
        for key, section in suite.items():
            if key.split("/")[-1] != node:
                continue
            for name, value in section["ros__parameters"].items():
                assert name in declared[node], f"suite_params.yaml: {node}.{name} undeclared"
                assert _ros_type(value) == _ros_type(declared[node][name]), (node, name, value)


@pytest.mark.parametrize("mode", ["lockstep", "realtime"])
def test_use_sim_time_follows_the_mode(mode):
    # trap (a): a realtime run has no /clock, so sim time would never advance
    _, params, _, _ = _launch({"mode": mode})
    assert params["sim"]["mode"] == mode
    for node in ("damping", "supervisor", "recorder"):
        assert params[node]["use_sim_time"] is (mode == "lockstep"), (node, mode, params[node])
    assert "use_sim_time" not in params["sim"]   # the simulator makes the clock
    # derived, so that no use_sim_time:=true can put a realtime run on a clock that stands
    root = ET.parse(LAUNCH).getroot()
    assert "use_sim_time" not in {a.get("name") for a in root.iter("arg")}


@pytest.mark.parametrize("spelling", ["quad", "/quad", "h1/etmx", "/h1/etmx", "/h1/etmx/"])
def test_any_namespace_spelling_gives_valid_names(spelling):
    # trap (b): "/$(var namespace)" made the recorder subscribe //h1/etmx/osem
    _, params, _, namespace = _launch({"namespace": spelling})
    want = "/" + spelling.strip("/")
    assert namespace == want and ROS_NAMESPACE.match(namespace), namespace
    recorder_ns = params["recorder"]["namespace"]
    assert recorder_ns == want and ROS_NAMESPACE.match(recorder_ns), recorder_ns


def test_integer_duration_reaches_the_simulator_as_a_double():
    # trap (c): duration_s:=10 was an integer, refused by the simulator's double
    for given, want in (("10", 10.0), ("0", 0.0), ("2.5", 2.5)):
        _, params, _, _ = _launch({"duration_s": given})
        value = params["sim"]["duration_s"]
        assert type(value) is float and value == want, (given, value)


def test_strings_stay_strings():
    # YAML would read law:=off as the boolean false and bag_path:=2024 as an integer
    _, params, _, _ = _launch({"law": "off", "bag_path": "2024", "mode": "realtime"})
    assert params["damping"]["control_law"] == "off"
    assert params["recorder"]["bag_path"] == "2024"
    assert params["sim"]["mode"] == "realtime"


def test_resolver_follows_launch_syntax():
    env = {"a": "x y", "n": "3"}
    r = _Resolver(env)
    assert r.resolve("plain") == ("plain", False)
    assert r.resolve("$(var a)/b") == ("x y/b", True)
    assert r.resolve(r"$(eval '\'$(var a)\' == \'x y\'')") == ("True", True)
    assert r.resolve("$(eval 'float($(var n))')") == ("3.0", True)
    assert r.resolve("""$(eval "'$(var n)' * 2")""") == ("33", True)
    assert _param_value("3", env) == 3 and _param_value("false", env) is False
    assert _param_value("$(var n)", env) == 3       # substituted, then YAML: an integer
    with pytest.raises(AssertionError, match="neither an <arg> nor a <let>"):
        r.resolve("$(var missing)")
