"""Every console script answers ``--help`` / ``-h`` at once, without starting ROS (issue 13).

The scripts are found from the packages themselves (the ``console_scripts`` of
``src/*/setup.py`` and of the installed distributions), so a script added later is
covered without touching this file. Each runs from the venv's ``bin`` in a subprocess
with ``ROS_DOMAIN_ID`` set to something that is not a number: a script that initialised
rclpy despite ``--help`` would fail there with rcl's error instead of passing quietly,
and a node that got further would print ROS log lines, which are looked for too.
"""

import ast
import importlib.metadata
import os
import re
import resource
import subprocess
import sys
import time
from pathlib import Path

import pytest

from quad_msgs_tools.node_runtime import (attribute_docs, check_command_line, node_usage,
                                          run_nodes_main, user_arguments)

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
DISTRIBUTIONS = ("quad_msgs_tools", "quad_plant_sim", "quad_damping")
#: The issue's bound on one ``--help`` [s], held against the script's CPU time (user +
#: system): its own work, whatever else loads the machine. Wall time is only bounded by
#: WALL_BOUND_S: with the load average at 3.6 on the 2 cores, a 1.2 s CPU ``quad-bringup
#: --help`` took 4.6 s of wall time, so a wall bound of 5 s would pass or fail by luck.
HELP_BOUND_S = 5.0
WALL_BOUND_S = 30.0
#: A line of rcutils' console logger: ``[INFO] [1700000000.123456789] [sim]: ...``.
ROS_LOG_LINE = re.compile(r"^\[(DEBUG|INFO|WARN|ERROR|FATAL)\] \[\d+\.\d+\] ", re.M)


def _declared_scripts():
    """{script: 'module:function'} of every ``src/*/setup.py`` and installed distribution."""
    out = {}
    for setup in sorted(ROOT.glob("src/*/setup.py")):
        for node in ast.walk(ast.parse(setup.read_text())):
            if isinstance(node, ast.Dict):
                for k, v in zip(node.keys, node.values):
                    if isinstance(k, ast.Constant) and k.value == "console_scripts":
                        out.update(s.value.replace(" ", "").split("=", 1) for s in v.elts)
    for dist in DISTRIBUTIONS:
        try:
            eps = importlib.metadata.distribution(dist).entry_points
        except importlib.metadata.PackageNotFoundError:
            continue
        out.update({e.name: e.value.replace(" ", "") for e in eps if e.group == "console_scripts"})
    return out


SCRIPTS = _declared_scripts()
#: The node scripts whose help lists the parameters (their tables are the nodes' own).
NODE_SCRIPTS = ("quad-sim", "quad-damping", "quad-supervisor")


def _cpu_of_children():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _run(script, *argv, timeout_s=60.0, domain="not-a-domain"):
    """Run ``script argv...`` from the venv; (CompletedProcess, wall s, CPU s of the child)."""
    path = BIN / script
    assert path.exists(), f"{path} missing: run ./scripts/bootstrap.sh to install {script}"
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), PYTHONUNBUFFERED="1")
    cpu0, t0 = _cpu_of_children(), time.monotonic()
    # the timeout only bounds a broken script (one that started a node and spins)
    proc = subprocess.run([str(path), *argv], capture_output=True, text=True, env=env,
                          timeout=timeout_s, stdin=subprocess.DEVNULL)
    return proc, time.monotonic() - t0, _cpu_of_children() - cpu0


def test_every_script_is_found():
    assert set(NODE_SCRIPTS) <= set(SCRIPTS), sorted(SCRIPTS)
    assert len(SCRIPTS) >= 9, sorted(SCRIPTS)


@pytest.mark.slow
@pytest.mark.parametrize("flag", ["--help", "-h"])
@pytest.mark.parametrize("script", sorted(SCRIPTS))
def test_help_answers_without_starting_ros(script, flag):
    proc, wall, cpu = _run(script, flag)
    print(f"{script} {flag}: {wall:.2f} s wall, {cpu:.2f} s CPU")
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"{script} {flag} exited {proc.returncode}:\n{out[-2000:]}"
    assert "usage" in proc.stdout.lower(), proc.stdout[:500]
    assert not ROS_LOG_LINE.search(out), f"{script} {flag} printed ROS log lines:\n{out[-2000:]}"
    # rcl's refusal of the domain: the script initialised rclpy
    assert "RCLError" not in out and "not an integral number" not in out, out[-2000:]
    assert "Traceback" not in out, out[-2000:]
    assert cpu < HELP_BOUND_S, f"{script} {flag} took {cpu:.2f} s of CPU"
    assert wall < WALL_BOUND_S, f"{script} {flag} took {wall:.2f} s"


def _node_tables():
    from quad_plant_sim.sim_params import READ_ONLY, RUNTIME
    from quad_damping.nodes.parameters import DAMPING_DEFAULTS, SUPERVISOR_DEFAULTS
    sim = {n: d for n, (d, _) in {**READ_ONLY, **RUNTIME}.items()}
    return {"quad-sim": sim, "quad-damping": DAMPING_DEFAULTS,
            "quad-supervisor": SUPERVISOR_DEFAULTS}


@pytest.mark.slow
@pytest.mark.parametrize("script", NODE_SCRIPTS)
def test_node_help_lists_every_parameter_with_its_default(script):
    proc, _, _ = _run(script, "--help")
    assert proc.returncode == 0, proc.stderr[-2000:]
    listed = dict(re.findall(r"^  (\S+) \(\w+, default (.*)\)$", proc.stdout, re.M))
    declared = _node_tables()[script]
    assert set(listed) == set(declared), set(declared) ^ set(listed)
    for name, default in declared.items():
        if isinstance(default, bool):
            assert listed[name] == str(default).lower(), name
        elif isinstance(default, (int, float)):
            assert float(listed[name]) == default, name
        elif isinstance(default, str):
            assert listed[name] == f'"{default}"', name


@pytest.mark.slow
@pytest.mark.parametrize("script", NODE_SCRIPTS)
def test_node_refuses_unknown_arguments_in_one_line(script):
    proc, _, cpu = _run(script, "--bogus", "x", "--ros-args", "-r", "__ns:=/quad")
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "--bogus x" in lines[0] and "--ros-args" in lines[0], lines
    assert cpu < HELP_BOUND_S


@pytest.mark.slow
def test_ros_arguments_rcl_refuses_give_one_line():
    # -h after --ros-args is ROS's (no help from us); rcl's refusal is one line, exit 2
    from quad_msgs_tools.ros_testing import unique_domain_id
    # a valid domain of its own, so that rcl gets as far as the arguments
    proc, _, _ = _run("quad-sim", "--ros-args", "-h", domain=unique_domain_id())
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stdout == "" and proc.stderr.strip().splitlines() == [
        "quad-sim: error: UnknownROSArgsError: ['-h']"], proc.stderr


# ----------------------------------------------------------------- the pure helpers
def test_user_arguments_follow_rcl_sections():
    assert user_arguments(["p"]) == []
    assert user_arguments(["p", "--help"]) == ["--help"]
    # inside --ros-args a -h is ROS's; '--' ends the ROS section, so what follows is ours
    assert user_arguments(["p", "--ros-args", "-h"]) == []
    assert user_arguments(["p", "x", "--ros-args", "-p", "a:=1", "--", "-h", "--ros-args",
                           "-r", "__ns:=/q"]) == ["x", "-h"]


def test_check_command_line(capsys):
    calls = []

    def usage():
        calls.append(1)
        return "usage: prog\n"

    assert check_command_line(["prog", "--ros-args", "-r", "__ns:=/q"], usage) is None
    assert calls == []                                  # the text is built only for --help
    assert check_command_line(["/x/prog", "-h"], usage) == 0
    assert capsys.readouterr().out == "usage: prog\n"
    assert check_command_line(["/x/prog", "--bad"], usage) == 2
    err = capsys.readouterr().err
    assert err.startswith("prog: error: ") and "--bad" in err and err.count("\n") == 1


def test_run_nodes_main_answers_help_before_init(capsys):
    import rclpy

    def factory(_context):
        raise AssertionError("no node may be built for --help")

    was_ok = rclpy.ok()
    assert run_nodes_main(factory, args=["quad-x", "--help"], usage="usage: quad-x\n") == 0
    assert capsys.readouterr().out == "usage: quad-x\n"
    assert run_nodes_main(factory, args=["quad-x", "-v"], usage="u", prog="quad-x") == 2
    assert "quad-x: error: unrecognized argument(s) -v" in capsys.readouterr().err
    assert rclpy.ok() == was_ok                         # the default context was not initialised


def test_node_usage_layout():
    text = node_usage("quad-x", "Summary of ``x`` with :class:`a.B`.\n\nMore text.",
                      [("read-only parameters", {"rate_hz": (256.0, "rate ``[Hz]``"),
                                                 "kicks": (list, "timed kicks"),
                                                 "on": (True, ""), "name": ("", "a name")})])
    lines = text.splitlines()
    assert lines[0] == "usage: quad-x [-h] [--ros-args ROS_ARGUMENTS...]"
    assert "Summary of x with a.B." in text and "More text" not in text
    assert "  rate_hz (double, default 256.0)" in lines and "      rate [Hz]" in lines
    assert "  kicks (string_array, default [])" in lines
    assert "  on (bool, default true)" in lines and '  name (string, default "")' in lines


def test_attribute_docs_reads_the_numpy_section():
    class Cfg:
        """Settings.

        Parameters
        ----------
        ignored : int
            Not an attribute.

        Attributes
        ----------
        fs : float
            Sample rate
            [Hz].
        mode : str
            Mode.

        Notes
        -----
        Free text : not an attribute.
        """

    assert attribute_docs(Cfg) == {"fs": "Sample rate [Hz].", "mode": "Mode."}
    from quad_damping.supervisor import SupervisorConfig
    from quad_damping.nodes.parameters import SUPERVISOR_CONFIG_NAMES
    docs = attribute_docs(SupervisorConfig)
    assert all(docs.get(n) for n in SUPERVISOR_CONFIG_NAMES), set(SUPERVISOR_CONFIG_NAMES) - set(docs)
