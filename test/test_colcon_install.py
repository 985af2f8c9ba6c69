"""`colcon build` of the three packages, then everything run from the installed tree (issue 13).

In a temporary workspace outside the repository: copy ``src/`` and ``config/`` in, run
``colcon build --base-paths src --merge-install`` with the venv's colcon and python, then
delete the sources, the build and the log directory, so only ``install/`` is left. Each
later step is one ``bash`` that does ``source install/setup.bash`` and then what
``ros2 run PKG EXE`` does (``ros2`` itself is not among the PyPI wheels): look the package
prefix up in the ament index and execute ``<prefix>/lib/PKG/EXE``. It checks:

* every module of the three packages is imported from ``install/`` (the venv's editable
  installs of the same packages come after ``PYTHONPATH`` on ``sys.path``, and would
  otherwise hide a module missing from the install), and ``quad_msgs_tools.paths`` finds
  the configuration through the ament index (``share/quad_msgs_tools/config``), with
  ``QUAD_CONFIG_DIR`` unset and the source tree gone;
* each package's ``lib/PKG`` holds exactly its console scripts;
* ``quad-model modes --json`` reads its suspension from the installed config;
* a 5 s lockstep ``quad-bringup`` (simulator, damping node, supervisor, recorder, a kick
  and a law switch) exits 0 with ``result : OK (complete)``, every sample recorded, and
  the installed ``quad-review`` reads its bag;
* the node executables themselves (what ``ros2 launch quad_damping quad_suite.launch.xml``
  starts; bring-up starts the same modules with ``python -m``): ``quad-sim`` runs a
  2 s lockstep run against the installed ``quad-damping`` and ends by itself, and the
  damping node, the supervisor and the recorder exit 0 on SIGINT;
* the ``$(find-pkg-share ...)`` paths of the installed launch file exist.
"""

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip(
    "colcon_core",
    reason="colcon is not installed: requirements.txt pins colcon-common-extensions, "
           "./scripts/bootstrap.sh installs it")

from quad_msgs_tools.ros_testing import unique_domain_id  # noqa: E402

pytestmark = [pytest.mark.slow, pytest.mark.ros]

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("quad_msgs_tools", "quad_plant_sim", "quad_damping")
PY = sys.executable
PYVER = f"python{sys.version_info.major}.{sys.version_info.minor}"

#: One step from the installed tree: source install/setup.bash, then `ros2 run PKG EXE ARGS`
#: (the package prefix from the ament index, then <prefix>/lib/PKG/EXE) or, for PKG '-',
#: the installed python with ARGS.
RUN_SH = r'''
source "$QUAD_TEST_INSTALL/setup.bash" || exit 96
pkg=$1; exe=$2; shift 2
if [ "$pkg" = "-" ]; then exec "$QUAD_TEST_PYTHON" "$@"; fi
prefix=$("$QUAD_TEST_PYTHON" -c 'import sys
from ament_index_python.packages import get_package_prefix
print(get_package_prefix(sys.argv[1]))' "$pkg") || { echo "ros2 run: no package $pkg" >&2; exit 97; }
[ -x "$prefix/lib/$pkg/$exe" ] || { echo "ros2 run: no executable $exe in $pkg" >&2; exit 98; }
exec "$prefix/lib/$pkg/$exe" "$@"
'''

#: Run in the installed python: where each module and the configuration come from.
PROBE = r'''
import importlib, json, os, sys
from ament_index_python.packages import get_package_share_directory
from quad_msgs_tools import paths
out = {"modules": {}, "config_dir": str(paths.config_dir()),
       "QUAD_CONFIG_DIR": os.environ.get("QUAD_CONFIG_DIR"),
       "share": {p: get_package_share_directory(p) for p in sys.argv[2:]}}
for name in json.loads(sys.argv[1]):
    out["modules"][name] = importlib.import_module(name).__file__
print(json.dumps(out))
'''


def _module_names(src):
    """Dotted names of every module of the three packages under ``src``."""
    names = []
    for pkg in PACKAGES:
        base = src / pkg
        for f in sorted((base / pkg).rglob("*.py")):
            if f.name == "__main__.py":        # runs its CLI when imported
                continue
            parts = f.relative_to(base).with_suffix("").parts
            names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


def _console_scripts(setup_py):
    """Console-script names declared in a setup.py (``'name = module:func'`` strings)."""
    return set(re.findall(r"['\"]([\w-]+)\s*=\s*[\w.]+:\w+['\"]", setup_py.read_text()))


def _tail(text, n=4000):
    return text if len(text) <= n else "..." + text[-n:]


class Installed:
    """The built workspace: ``install`` and a ``run`` that executes one step from it."""

    def __init__(self, ws, env):
        self.ws, self.install = ws, ws / "install"
        self.env = dict(env, QUAD_TEST_INSTALL=str(self.install), QUAD_TEST_PYTHON=PY)
        self.outside = ws / "cwd"          # cwd of every step: not the repository
        self.outside.mkdir()

    def _argv(self, pkg, exe, args):
        return ["bash", "-c", RUN_SH, "ros2-run", pkg, exe, *map(str, args)]

    def run(self, pkg, exe, *args, timeout=120, extra_env=None):
        env = dict(self.env, **(extra_env or {}))
        p = subprocess.run(self._argv(pkg, exe, args), cwd=self.outside, env=env, text=True,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
        return p.returncode, p.stdout

    def start(self, pkg, exe, *args, log, extra_env=None):
        """Start a step in the background (the bash execs the node: signals reach it)."""
        env = dict(self.env, **(extra_env or {}))
        f = open(log, "w")
        proc = subprocess.Popen(self._argv(pkg, exe, args), cwd=self.outside, env=env,
                                stdout=f, stderr=subprocess.STDOUT, start_new_session=True)
        proc.log_file, proc.log_path = f, log
        return proc


def _clean_env(ws):
    env = dict(os.environ)
    for k in ("AMENT_PREFIX_PATH", "COLCON_PREFIX_PATH", "CMAKE_PREFIX_PATH", "PYTHONPATH",
              "QUAD_CONFIG_DIR", "QUAD_OUT_DIR", "COLCON_DEFAULTS_FILE", "ROS_DOMAIN_ID"):
        env.pop(k, None)
    venv_bin = str(Path(PY).parent)        # no editable console script found by accident
    env["PATH"] = os.pathsep.join(p for p in env.get("PATH", "").split(os.pathsep)
                                  if p and p != venv_bin) or "/usr/bin:/bin"
    env["COLCON_HOME"] = str(ws / "colcon_home")   # no user defaults (e.g. symlink-install)
    env["PYTHONUNBUFFERED"] = "1"
    return env


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    ws = tmp_path_factory.mktemp("colcon_ws")
    ignore = shutil.ignore_patterns("*.egg-info", "__pycache__", "*.pyc", "build", "install",
                                    "log")
    for pkg in PACKAGES:
        shutil.copytree(ROOT / "src" / pkg, ws / "src" / pkg, ignore=ignore)
    shutil.copytree(ROOT / "config", ws / "config", ignore=ignore)
    env = _clean_env(ws)
    names = _module_names(ws / "src")
    scripts = {pkg: _console_scripts(ws / "src" / pkg / "setup.py") for pkg in PACKAGES}

    t0 = time.monotonic()
    build = subprocess.run(
        [PY, "-c", "import sys; from colcon_core.command import main; sys.exit(main())",
         "build", "--base-paths", "src", "--merge-install"],
        cwd=ws, env=env, text=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        timeout=600)
    build_s = time.monotonic() - t0
    if build.returncode != 0:
        logs = "".join(f"\n--- {p}:\n{_tail(p.read_text(), 2000)}"
                       for p in sorted((ws / "log").glob("latest_build/*/stderr.log")))
        pytest.fail(f"colcon build failed ({build.returncode}):\n{_tail(build.stdout)}{logs}")
    assert re.search(r"Summary: 3 packages finished", build.stdout), build.stdout
    # only the installed tree is left: no source, build or log directory to fall back on
    for d in ("src", "config", "build", "log"):
        shutil.rmtree(ws / d)
    inst = Installed(ws, env)
    inst.modules, inst.scripts, inst.build_s = names, scripts, build_s
    print(f"\n[colcon] build took {build_s:.1f} s")
    return inst


def test_installed_tree_is_complete_and_config_comes_from_the_ament_index(installed):
    site = installed.install / "lib" / PYVER / "site-packages"
    code, out = installed.run("-", "-", "-c", PROBE, json.dumps(installed.modules),
                              *PACKAGES)
    assert code == 0, _tail(out)
    probe = json.loads(out.strip().splitlines()[-1])
    assert probe["QUAD_CONFIG_DIR"] is None
    outside = {m: f for m, f in probe["modules"].items() if site not in Path(f).parents}
    assert not outside, f"modules not imported from {site}: {outside}"
    assert len(probe["modules"]) == len(installed.modules) > 50
    share = installed.install / "share"
    assert probe["share"] == {p: str(share / p) for p in PACKAGES}
    assert probe["config_dir"] == str(share / "quad_msgs_tools" / "config")
    for name in ("suite_params.yaml", "quad_aligo.yaml", "quad_osems.yaml", "review.yaml",
                 "multimode_design.yaml", "modal_design.yaml", "gain_states.yaml"):
        assert (share / "quad_msgs_tools" / "config" / name).is_file(), name
    # package data the code reads from its own package directory
    assert (site / "quad_plant_sim" / "data" / "suspoint_L.mat").is_file()
    for pkg in PACKAGES:
        assert (share / "ament_index" / "resource_index" / "packages" / pkg).is_file()
        assert (share / pkg / "package.xml").is_file()
        lib = installed.install / "lib" / pkg
        got = {p.name for p in lib.iterdir()} if lib.is_dir() else set()
        assert got == installed.scripts[pkg], f"lib/{pkg}: {sorted(got)}"


def test_quad_model_reads_the_installed_config(installed):
    code, out = installed.run("quad_plant_sim", "quad-model", "modes", "--json")
    assert code == 0, _tail(out)
    d = json.loads(out)
    assert Path(d["config"]) == (installed.install / "share" / "quad_msgs_tools" / "config"
                                 / "quad_aligo.yaml")
    assert len(d["modes"]) == 24
    assert all(m["frequency_hz"] > 0 for m in d["modes"])


def test_short_lockstep_bringup_from_the_installed_tree(installed):
    out_dir = installed.ws / "bringup"
    code, out = installed.run(
        "quad_damping", "quad-bringup", "--duration", "5", "--kick", "1:L:1e-3",
        "--switch-at", "3:hybrid", "--domain-id", unique_domain_id(91), "--out", out_dir,
        "--quiet", timeout=300)
    assert code == 0, _tail(out)
    assert re.search(r"^result\s*:\s*OK \(complete\)\s*$", out, re.M), _tail(out)
    s = json.loads((out_dir / "summary.json").read_text())
    assert s["ok"] and s["end_reason"] == "complete"
    assert s["samples"] == 5 * 256 and s["missed_cycles"] == 0
    assert set(s["exit_codes"].values()) == {0}, s["exit_codes"]
    assert Path(s["params_file"]) == (installed.install / "share" / "quad_msgs_tools"
                                      / "config" / "suite_params.yaml")
    assert [(r["law"], r["t_applied"], r["ok"]) for r in s["law_switches"]] == \
        [("hybrid", 3.0, True)]
    assert "recorded          : osem 1280/1280, drive 1280/1280" in out, _tail(out)

    code, out = installed.run("quad_msgs_tools", "quad-review", s["bag"], "--json")
    assert code == 0, _tail(out)
    review = json.loads(out)
    assert review["sample_rate_hz"] == 256.0 and review["namespace"] == "/quad"


def test_node_executables_run_a_lockstep_run(installed):
    """The launch file's nodes, started as its <node pkg= exec=> would (ros2 run)."""
    logs = installed.ws / "nodes"
    logs.mkdir()
    params = installed.install / "share" / "quad_msgs_tools" / "config" / "suite_params.yaml"
    dom = {"ROS_DOMAIN_ID": str(unique_domain_id(92))}
    ns = ["--ros-args", "-r", "__ns:=/quad", "--params-file", params]
    sim_time = ["-p", "use_sim_time:=true"]
    procs = {
        "damping": installed.start("quad_damping", "quad-damping", *ns, "-r", "__node:=damping",
                                   *sim_time, log=logs / "damping.log", extra_env=dom),
        "supervisor": installed.start("quad_damping", "quad-supervisor", *ns,
                                      "-r", "__node:=supervisor", *sim_time,
                                      log=logs / "supervisor.log", extra_env=dom),
        "recorder": installed.start("quad_msgs_tools", "quad-record", *ns,
                                    "-r", "__node:=recorder", *sim_time,
                                    "-p", f"bag_path:={logs / 'bag'}",
                                    log=logs / "recorder.log", extra_env=dom),
    }
    codes = {}
    try:
        # the simulator waits for its three osem subscribers, then runs 2 s in lockstep
        # (each sample waits for the damping node's drive) and ends by itself
        code, out = installed.run(
            "quad_plant_sim", "quad-sim", *ns, "-r", "__node:=sim", "-p", "mode:=lockstep",
            "-p", "duration_s:=2.0", "-p", "exit_when_done:=true",
            "-p", "wait_for_subscribers:=3", "-p", f"summary_path:={logs / 'sim.json'}",
            timeout=180, extra_env=dom)
        assert code == 0, _tail(out)
        sim = json.loads((logs / "sim.json").read_text())
        assert sim["samples"] == 512 and sim["missed_cycles"] == 0, sim
    finally:
        for name, p in procs.items():
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
        for name, p in procs.items():
            try:
                codes[name] = p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                codes[name] = p.wait()
            p.log_file.close()
    text = {n: _tail(Path(p.log_path).read_text(), 1500) for n, p in procs.items()}
    assert codes == {n: 0 for n in procs}, (codes, text)
    assert (logs / "bag" / "metadata.yaml").is_file(), text["recorder"]


def test_launch_file_paths_exist_in_the_install(installed):
    launch = installed.install / "share" / "quad_damping" / "launch" / "quad_suite.launch.xml"
    assert launch.is_file()
    refs = re.findall(r"\$\(find-pkg-share (\w+)\)(/[\w./-]*)", launch.read_text())
    assert refs, "no $(find-pkg-share) in the launch file"
    for pkg, rel in refs:
        assert (installed.install / "share" / pkg / rel.lstrip("/")).exists(), (pkg, rel)
