"""Where the configuration is found: environment, ament index, source tree."""

from pathlib import Path

import pytest

from quad_msgs_tools import paths


def test_source_tree_is_found_by_layout(monkeypatch):
    monkeypatch.delenv("QUAD_CONFIG_DIR", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    d = paths.config_dir()
    assert d.name == "config" and (d.parent / "src" / "quad_msgs_tools").is_dir()
    assert paths.config_path("suite_params.yaml") == d / "suite_params.yaml"


def test_environment_wins(monkeypatch, tmp_path):
    monkeypatch.setenv("QUAD_CONFIG_DIR", str(tmp_path))
    assert paths.config_dir() == tmp_path


def test_ament_index_of_an_install(monkeypatch, tmp_path):
    pytest.importorskip("ament_index_python")
    # what colcon installs: the package's resource marker and its share/.../config
    (tmp_path / "share" / "ament_index" / "resource_index" / "packages").mkdir(parents=True)
    (tmp_path / "share" / "ament_index" / "resource_index" / "packages" / paths.PACKAGE).touch()
    cfg = tmp_path / "share" / paths.PACKAGE / "config"
    cfg.mkdir(parents=True)
    monkeypatch.delenv("QUAD_CONFIG_DIR", raising=False)
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))
    assert paths.config_dir() == cfg


def test_an_existing_path_is_kept(tmp_path):
    f = tmp_path / "mine.yaml"
    f.write_text("x: 1\n")
    assert paths.config_path(str(f)) == Path(f)
