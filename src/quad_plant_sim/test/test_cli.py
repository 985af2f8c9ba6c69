"""Tests of the ``quad-model`` command line."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from quad_msgs_tools.paths import config_path
from quad_plant_sim.cli import main


def test_modes_json(capsys):
    assert main(["modes", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    modes = doc["modes"]
    assert len(modes) == 24
    assert set(modes[0]) == {"frequency_hz", "family", "dominant"}
    assert {m["family"] for m in modes} == {"L/P", "T/R", "Y", "V"}
    f = [m["frequency_hz"] for m in modes]
    assert f == sorted(f)
    assert f[0] == pytest.approx(0.3256, rel=1e-3)
    assert all(m["dominant"].split(".")[0] in ("M0", "L1", "L2", "L3") for m in modes)


def test_modes_table_for_triple(capsys):
    assert main(["modes", "--config", "triple_example.yaml"]) == 0
    out = capsys.readouterr().out
    assert "18 modes" in out
    rows = [line for line in out.splitlines() if line and not line.startswith("#")
            and line.split()[0].isdigit()]
    assert len(rows) == 18


def test_modes_perturbed_reports_the_draw(capsys):
    assert main(["modes", "--json", "--perturb-seed", "3"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert "z_offsets_m" in doc["perturbation"]
    assert len(doc["modes"]) == 24


def test_bad_config_exits_2_and_names_the_field(tmp_path, capsys):
    with open(config_path("quad_aligo.yaml"), encoding="utf-8") as fh:
        doc = yaml.safe_load(fh)
    doc["suspension"]["stages"][2]["mass_kg"] = -1.0
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(doc))
    assert main(["modes", "--config", str(p)]) == 2
    err = capsys.readouterr().err
    assert "stages[2].mass_kg: must be > 0" in err


def test_plot_writes_pngs(tmp_path, capsys):
    out = tmp_path / "plots"
    assert main(["plot", "--out", str(out), "--fmin", "0.1", "--fmax", "20",
                 "--points", "300"]) == 0
    files = sorted(p.name for p in out.glob("*.png"))
    for name in ("bode_M0L_to_M0L.png", "bode_M0L_to_L3L.png", "bode_M0P_to_L3P.png",
                 "bode_M0Y_to_L3Y.png", "bode_SPL_to_L3L.png", "bode_overview.png"):
        assert name in files
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["plot", "--out", str(out), "--fmin", "5", "--fmax", "1"]) == 2


def test_console_script_runs():
    exe = Path(sys.executable).with_name("quad-model")
    if not exe.exists():
        pytest.skip("console script not installed next to this interpreter")
    res = subprocess.run([str(exe), "modes", "--json"], capture_output=True, text=True,
                         timeout=120, env=dict(os.environ))
    assert res.returncode == 0, res.stderr
    assert len(json.loads(res.stdout)["modes"]) == 24


def test_modes_perturb_seed_prints_the_perturbed_plant(capsys):
    from quad_plant_sim.model import build_quad_model
    assert main(["modes", "--json", "--perturb-seed", "4"]) == 0
    doc = json.loads(capsys.readouterr().out)
    truth = build_quad_model().perturbed(4)
    assert doc["perturbation"] == json.loads(json.dumps(truth.perturbation))
    assert [m["frequency_hz"] for m in doc["modes"]] == list(truth.frequencies_hz())
    assert main(["modes", "--perturb-seed", "4"]) == 0
    text = capsys.readouterr().out
    assert f"{truth.frequencies_hz()[0]:15.4f}" in text
