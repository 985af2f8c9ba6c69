"""The XML launch file parses, names executables that exist, and uses declared arguments."""

import ast
import importlib
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / "src" / "quad_damping" / "launch" / "quad_suite.launch.xml"


def console_scripts(pkg):
    """Entry points declared in src/<pkg>/setup.py: {script: 'module:function'}."""
    tree = ast.parse((ROOT / "src" / pkg / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for k, v in zip(node.keys, node.values):
                if isinstance(k, ast.Constant) and k.value == "console_scripts":
                    return dict(s.value.replace(" ", "").split("=", 1) for s in v.elts)
    return {}


def test_launch_file_parses_and_names_existing_executables():
    root = ET.parse(LAUNCH).getroot()
    assert root.tag == "launch"
    nodes = list(root.iter("node"))
    assert {n.get("name") for n in nodes} == {"sim", "damping", "supervisor", "recorder"}
    for n in nodes:
        scripts = console_scripts(n.get("pkg"))
        assert n.get("exec") in scripts, f"{n.get('pkg')} declares no {n.get('exec')}"
        target = scripts[n.get("exec")]
        module, func = target.split(":")
        if n.get("name") == "recorder":
            # another part's module: check the declaration, import only if it is there
            if importlib.util.find_spec(module) is None:
                continue
        assert callable(getattr(importlib.import_module(module), func))


def test_launch_arguments_are_declared_and_params_file_exists():
    text = LAUNCH.read_text()
    root = ET.fromstring(text)
    # <let> values (derived from the arguments) are launch configurations too
    declared = {a.get("name") for a in [*root.iter("arg"), *root.iter("let")]}
    used = set(re.findall(r"\$\(var (\w+)\)", text))
    assert used <= declared, used - declared
    params = yaml.safe_load((ROOT / "config" / "suite_params.yaml").read_text())
    for key in ("/**/sim", "/**/damping", "/**/supervisor"):
        assert "ros__parameters" in params[key]


def test_launch_param_names_are_declared_by_the_nodes():
    from quad_plant_sim import sim_node
    from quad_damping.nodes import damping_node
    from quad_damping.nodes import supervisor_node
    known = {
        "sim": set(sim_node._READ_ONLY) | set(sim_node._RUNTIME),
        "damping": set(damping_node.DEFAULTS),
        "supervisor": set(supervisor_node.DEFAULTS),
    }
    if importlib.util.find_spec("quad_msgs_tools.recorder_node") is not None:
        from quad_msgs_tools import recorder_node
        known["recorder"] = set(recorder_node._READ_ONLY) | {"flush_period_s"}
    root = ET.parse(LAUNCH).getroot()
    for n in root.iter("node"):
        names = {p.get("name") for p in n.iter("param") if p.get("name")}
        names.discard("use_sim_time")
        if n.get("name") in known:
            assert names <= known[n.get("name")], names - known[n.get("name")]
    # and every key of the parameter file is a declared parameter
    params = yaml.safe_load((ROOT / "config" / "suite_params.yaml").read_text())
    for key, section in params.items():
        name = key.split("/")[-1]
        if name not in known:
            continue
        assert set(section["ros__parameters"]) <= known[name], \
            set(section["ros__parameters"]) - known[name]
