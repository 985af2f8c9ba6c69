"""Every package.xml declares, by its rosdep key, every module its Python code imports (issue 13).

``rosdep install --from-paths src`` installs what the package.xml files list, and nothing
else; a module imported but not declared works here (the venv has it) and fails on a
fresh ROS install. This test parses each package.xml (format 3) and compares its
dependencies with the imports (``ast``) of the package's modules and of its tests:

* every third-party module imported by ``<pkg>/<pkg>/`` has its key as an
  ``exec_depend`` (or ``depend``); by ``<pkg>/test/`` as one of those or a ``test_depend``;
* no declared key is left that nothing imports (a stale key installs for nothing);
* a module this test does not know fails with a message that says where to add it
  (``IMPORT_KEYS`` below, and the package.xml);
* keys of the pip convention (``python3-NAME-pip``, for modules without a key in
  rosdistro's ``rosdep/python.yaml``) are defined in ``rosdep/quad_suite.yaml`` and pinned
  in requirements.txt.
"""

import ast
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SUITE = ("quad_msgs_tools", "quad_plant_sim", "quad_damping")
ROSDEP_FILE = ROOT / "rosdep" / "quad_suite.yaml"

#: Third-party import name -> rosdep key. Keys of rosdistro's rosdep/python.yaml where it
#: has one; otherwise the pip convention python3-NAME-pip (defined in ROSDEP_FILE).
IMPORT_KEYS = {
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "tqdm": "python3-tqdm",
    "pytest": "python3-pytest",
    # no key in rosdistro's python.yaml:
    "control": "python3-control-pip",          # PyPI 'control' (python-control)
    "rosbags": "python3-rosbags-pip",
    "mcap": "python3-mcap-pip",
    "threadpoolctl": "python3-threadpoolctl-pip",
    "lz4": "python3-lz4-pip",                  # also pulled by rosbags and mcap
    "zstandard": "python3-zstandard-pip",      # also pulled by mcap
}
#: ROS packages imported by module name: the import name is the package name is the key.
ROS_PACKAGES = {"rclpy", "ament_index_python", "builtin_interfaces", "sensor_msgs",
                "geometry_msgs", "std_msgs", "diagnostic_msgs", "rcl_interfaces",
                "rosgraph_msgs", "std_srvs", "lifecycle_msgs"}
#: Declared for something other than an import, with the reason.
NON_IMPORT_KEYS = {
    "python3-setuptools": "setup.py (build_depend)",
    "ros2launch": "the launch files in launch/ (`ros2 launch`)",
}
RUNTIME_TAGS = ("exec_depend", "depend", "run_depend")
TEST_TAGS = RUNTIME_TAGS + ("test_depend",)


def _imports(files):
    """{top-level module: [file:line, ...]} of the absolute imports in ``files``."""
    out = {}
    for f in files:
        tree = ast.parse(f.read_text(), filename=str(f))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                top = name.split(".")[0]
                if top not in sys.stdlib_module_names:
                    out.setdefault(top, []).append(f"{f.relative_to(ROOT)}:{node.lineno}")
    return out


def _keys_of(pkg, imports):
    """{rosdep key: where} for the imports of package ``pkg`` (its own name left out)."""
    keys, unknown = {}, []
    for mod, where in sorted(imports.items()):
        if mod == pkg:
            continue
        if mod in SUITE or mod in ROS_PACKAGES:
            key = mod
        elif mod in IMPORT_KEYS:
            key = IMPORT_KEYS[mod]
        else:
            unknown.append(f"{mod} (imported at {where[0]})")
            continue
        keys.setdefault(key, where[0])
    assert not unknown, (
        f"{pkg}: imports of unknown modules {unknown}: add 'module: rosdep key' to "
        f"IMPORT_KEYS of {Path(__file__).name} (the key of rosdistro's rosdep/python.yaml, or "
        "python3-NAME-pip defined in rosdep/quad_suite.yaml) and the key to the package.xml")
    return keys


def _package_xml(pkg):
    root = ET.parse(ROOT / "src" / pkg / "package.xml").getroot()
    deps = {}
    for child in root:
        if child.tag.endswith("depend"):
            deps.setdefault(child.tag, set()).add(child.text.strip())
    return root, deps


def _declared(deps, tags):
    return set().union(*(deps.get(t, set()) for t in tags))


@pytest.mark.parametrize("pkg", SUITE)
def test_package_xml_is_format_3_ament_python(pkg):
    root, deps = _package_xml(pkg)
    assert root.tag == "package" and root.get("format") == "3"
    assert root.findtext("name") == pkg
    assert root.findtext("export/build_type") == "ament_python"
    assert (ROOT / "src" / pkg / "resource" / pkg).is_file(), "ament resource marker"
    # setup.py imports setuptools
    assert "python3-setuptools" in _declared(deps, ("build_depend", "buildtool_depend",
                                                    "depend"))


@pytest.mark.parametrize("pkg", SUITE)
def test_every_imported_module_is_a_declared_dependency(pkg):
    _, deps = _package_xml(pkg)
    base = ROOT / "src" / pkg
    runtime = _keys_of(pkg, _imports(sorted((base / pkg).rglob("*.py"))))
    tests = _keys_of(pkg, _imports(sorted((base / "test").rglob("*.py"))))

    exec_declared = _declared(deps, RUNTIME_TAGS)
    missing = {k: w for k, w in runtime.items() if k not in exec_declared}
    assert not missing, f"{pkg}/package.xml lacks <exec_depend> for {missing}"
    test_declared = _declared(deps, TEST_TAGS)
    missing = {k: w for k, w in tests.items() if k not in test_declared}
    assert not missing, f"{pkg}/package.xml lacks <test_depend> for {missing}"

    # nothing stale: each declared key is imported (by the code, or for test_depend by
    # the tests), or has its stated non-import reason
    stale = sorted(k for k in exec_declared
                   if k not in runtime and k not in NON_IMPORT_KEYS)
    assert not stale, f"{pkg}/package.xml declares {stale}, which {pkg}/{pkg} never imports"
    stale = sorted(k for k in deps.get("test_depend", set())
                   if k not in tests and k not in NON_IMPORT_KEYS)
    assert not stale, f"{pkg}/package.xml test_depends on {stale}, which its tests never import"
    has_launch = bool(list((base / "launch").glob("*.launch.*")))
    assert ("ros2launch" in exec_declared) == has_launch, (
        f"{pkg}: <exec_depend>ros2launch</exec_depend> exactly when it installs launch files")


def test_pip_convention_keys_are_defined_and_pinned():
    rules = yaml.safe_load(ROSDEP_FILE.read_text())
    pins = {}
    for line in (ROOT / "requirements.txt").read_text().splitlines():
        m = re.match(r"^\s*([A-Za-z0-9_.\-]+)(\[[^\]]*\])?==", line)
        if m:
            pins[m.group(1).lower().replace("_", "-")] = line.strip()
    declared = set()
    for pkg in SUITE:
        _, deps = _package_xml(pkg)
        declared |= {k for k in _declared(deps, TEST_TAGS) if k.endswith("-pip")}
    assert declared == set(rules), (
        f"pip-convention keys in package.xml {sorted(declared)} != "
        f"keys defined in {ROSDEP_FILE.relative_to(ROOT)} {sorted(rules)}")
    for key, rule in rules.items():
        assert key.startswith("python3-") and key.endswith("-pip"), key
        for os_name in ("ubuntu", "debian"):
            packages = rule[os_name]["pip"]["packages"]
            for p in packages:
                assert p.lower() in pins, f"{key}: pip package {p} not pinned in requirements.txt"
    # the table and the rules agree
    for mod, key in IMPORT_KEYS.items():
        if key.endswith("-pip"):
            assert key in rules, f"{mod}: {key} not defined in {ROSDEP_FILE.name}"


def test_package_xml_parses_with_catkin_pkg():
    """What colcon and rosdep read the manifests with (catkin_pkg validates format 3)."""
    catkin_pkg = pytest.importorskip(
        "catkin_pkg.package", reason="catkin_pkg comes with colcon (requirements.txt)")
    for pkg in SUITE:
        p = catkin_pkg.parse_package(ROOT / "src" / pkg / "package.xml")
        p.validate()
        assert p.package_format == 3 and p.name == pkg
        assert p.get_build_type() == "ament_python"
