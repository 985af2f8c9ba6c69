"""Tests of the top-mass OSEM geometry (quad_plant_sim.osem)."""

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml

from quad_plant_sim.osem import (
    OsemGeometry, load_osem_geometry, osem_geometry_from_dict, skew, uniform_matrix_error)

CONFIG = Path(__file__).resolve().parents[3] / "config" / "quad_osems.yaml"

# M0 mass and inertias of quad-parameters.md, for the radius-of-gyration check.
M0_MASS = 22.11
M0_I = {"roll": 0.4558, "pitch": 0.0712, "yaw": 0.4547}


@pytest.fixture(scope="module")
def cfg():
    with open(CONFIG) as fh:
        return yaml.safe_load(fh)


@pytest.fixture(scope="module")
def geo():
    return load_osem_geometry(CONFIG)


def test_names_and_shapes(geo):
    assert geo.names == ("F1", "F2", "F3", "LF", "RT", "SD")
    assert geo.euler_to_osem().shape == (6, 6)
    assert geo.sensing_matrix().shape == (6, 6)
    assert geo.actuation_matrix().shape == (6, 6)


def test_placement_one_radius_of_gyration(geo):
    """Offsets from the symmetry axes equal r_g = sqrt(I/m) to 0.1 mm (config rounding)."""
    rg = {k: np.sqrt(v / M0_MASS) for k, v in M0_I.items()}
    pos = dict(zip(geo.names, geo.positions))
    for n in ("F1", "F2", "F3"):
        assert abs(abs(pos[n][2]) - rg["pitch"]) < 1e-4
    for n in ("F2", "F3"):
        assert abs(abs(pos[n][1]) - rg["yaw"]) < 1e-4
    for n in ("LF", "RT"):
        assert abs(abs(pos[n][1]) - rg["roll"]) < 1e-4


def test_T_rows_match_closed_form(geo):
    """Row of T is [a, r x a]: F1 reads L + rP*P, LF reads V + rR*R, SD reads T."""
    T = geo.euler_to_osem()
    rP, rY, rR = 0.0567, 0.1434, 0.1436
    np.testing.assert_allclose(T[0], [1, 0, 0, 0, rP, 0], atol=1e-12)
    np.testing.assert_allclose(T[1], [1, 0, 0, 0, -rP, -rY], atol=1e-12)
    np.testing.assert_allclose(T[2], [1, 0, 0, 0, -rP, rY], atol=1e-12)
    np.testing.assert_allclose(T[3], [0, 0, 1, rR, 0, 0], atol=1e-12)
    np.testing.assert_allclose(T[4], [0, 0, 1, -rR, 0, 0], atol=1e-12)
    np.testing.assert_allclose(T[5], [0, 1, 0, 0, 0, 0], atol=1e-12)


def test_sensing_times_T_is_identity(geo):
    np.testing.assert_allclose(geo.sensing_matrix() @ geo.euler_to_osem(), np.eye(6),
                               atol=1e-12)
    np.testing.assert_allclose(geo.euler_to_osem() @ geo.sensing_matrix(), np.eye(6),
                               atol=1e-12)
    np.testing.assert_allclose(geo.actuation_matrix().T @ geo.euler_to_osem(), np.eye(6),
                               atol=1e-12)
    assert geo.condition_number < 100


@pytest.mark.parametrize("dof", range(6))
def test_pure_euler_motion_reads_back(geo, dof):
    """Readings computed point by point (d + theta x r, projected) read back exactly."""
    x = np.zeros(6)
    x[dof] = 1e-6 if dof < 3 else 3e-6
    d, th = x[:3], x[3:]
    readings = np.array([a @ (d + np.cross(th, r)) for r, a in zip(geo.positions, geo.axes)])
    np.testing.assert_allclose(readings, geo.euler_to_osem() @ x, rtol=0, atol=1e-20)
    np.testing.assert_allclose(geo.sensing_matrix() @ readings, x, rtol=0, atol=1e-18)


def test_euler_noise_factors(geo):
    """Equal independent OSEM noise n gives Euler noise sqrt(sum S_ij^2) n; closed forms
    from the triangle/pair layout: L = F1/2 + (F2+F3)/4, V = (LF+RT)/2, T = SD,
    R = (LF-RT)/(2 rR), P = (F1 - (F2+F3)/2)/(2 rP), Y = (F3-F2)/(2 rY)."""
    S = geo.sensing_matrix(np.zeros((6, 6)))
    rP, rY, rR = 0.0567, 0.1434, 0.1436
    expect = [np.sqrt(3 / 8), 1.0, np.sqrt(0.5), np.sqrt(0.5) / rR,
              np.sqrt(3 / 8) / rP, np.sqrt(0.5) / rY]
    np.testing.assert_allclose(np.sqrt((S ** 2).sum(axis=1)), expect, rtol=1e-12)


def test_actuation_produces_commanded_wrench(geo):
    """Coil forces along the axes at the positions sum to the commanded force/torque."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        wrench = rng.normal(size=6)
        f = geo.actuation_matrix() @ wrench
        force = sum(fi * a for fi, a in zip(f, geo.axes))
        torque = sum(np.cross(r, fi * a) for fi, r, a in zip(f, geo.positions, geo.axes))
        np.testing.assert_allclose(np.concatenate([force, torque]), wrench, atol=1e-12)
        np.testing.assert_allclose(geo.wrench_from_coils(f), wrench, atol=1e-12)


def test_wrench_from_coils_blocks(geo):
    F = np.arange(12.0).reshape(2, 6)
    W = geo.wrench_from_coils(F)
    np.testing.assert_allclose(W[1], geo.euler_to_osem().T @ F[1])
    with pytest.raises(ValueError, match="shape"):
        geo.wrench_from_coils(np.zeros(5))


def test_matrix_errors(geo):
    e = uniform_matrix_error(7, 0.1)
    assert e.shape == (6, 6) and np.all(np.abs(e) <= 0.1) and np.abs(e).max() > 0.05
    np.testing.assert_array_equal(e, uniform_matrix_error(7, 0.1))
    assert not np.array_equal(e, uniform_matrix_error(8, 0.1))
    T = geo.euler_to_osem()
    np.testing.assert_allclose(T @ geo.sensing_matrix(e), np.eye(6) + e, atol=1e-12)
    np.testing.assert_allclose(geo.actuation_matrix(e) @ T.T, np.eye(6) + e, atol=1e-12)
    # Zeros override a configured error and give the nominal matrix.
    np.testing.assert_allclose(geo.sensing_matrix(np.zeros((6, 6))), np.linalg.inv(T))


def test_configured_error_from_seed(cfg):
    c = copy.deepcopy(cfg)
    c["errors"] = {"sensing": {"uniform_peak": 0.1, "seed": 11},
                   "actuation": np.diag(np.full(6, 0.05)).tolist()}
    g = osem_geometry_from_dict(c)
    T = g.euler_to_osem()
    np.testing.assert_allclose(T @ g.sensing_matrix(), np.eye(6) + uniform_matrix_error(11, 0.1),
                               atol=1e-12)
    np.testing.assert_allclose(g.actuation_matrix() @ T.T, 1.05 * np.eye(6), atol=1e-12)


def test_cage_motion_matrix(geo):
    """A suspension-point pitch theta moves the cage at M0 (0.4162 m below) by -h*theta in x."""
    lam = geo.cage_motion_matrix()
    x_sp = np.array([0, 0, 0, 0, 1e-6, 0])
    np.testing.assert_allclose(lam @ x_sp, [-0.4162e-6, 0, 0, 0, 1e-6, 0], atol=1e-18)
    np.testing.assert_allclose(skew([1, 2, 3]) @ [4, 5, 6], np.cross([1, 2, 3], [4, 5, 6]))


def _with(cfg, name, **kw):
    c = copy.deepcopy(cfg)
    c["osems"][name].update(kw)
    return c


@pytest.mark.parametrize("axis, match", [
    ([0.0, 0.0, 0.0], "zero vector"),
    ([1.0, 0.1, 0.0], "not a unit vector"),
    ([2.0, 0.0, 0.0], "not a unit vector"),
    ([np.nan, 0.0, 1.0], "not finite"),
])
def test_bad_axes_rejected(cfg, axis, match):
    with pytest.raises(ValueError, match=match):
        osem_geometry_from_dict(_with(cfg, "SD", axis=axis))


def test_singular_placement_rejected(cfg):
    # F1 moved to the height of F2/F3: the face triangle collapses to a line, pitch is lost.
    with pytest.raises(ValueError, match=r"singular.*'P'"):
        osem_geometry_from_dict(_with(cfg, "F1", position_m=[0.069, 0.0, -0.0567]))
    # SD turned to sense x like the face sensors: y is unobservable.
    with pytest.raises(ValueError, match=r"singular.*'T'"):
        osem_geometry_from_dict(_with(cfg, "SD", axis=[1.0, 0.0, 0.0]))


def test_structural_config_errors(cfg):
    c = copy.deepcopy(cfg)
    del c["osems"]["RT"]
    with pytest.raises(ValueError, match=r"missing \['RT'\]"):
        osem_geometry_from_dict(c)
    c = copy.deepcopy(cfg)
    c["osems"]["XX"] = c["osems"]["F1"]
    with pytest.raises(ValueError, match=r"unknown \['XX'\]"):
        osem_geometry_from_dict(c)
    with pytest.raises(ValueError, match="3 numbers"):
        osem_geometry_from_dict(_with(cfg, "F2", position_m=[0.0, 0.1]))
    with pytest.raises(ValueError, match="position_m"):
        c = copy.deepcopy(cfg)
        del c["osems"]["F3"]["axis"]
        osem_geometry_from_dict(c)
    with pytest.raises(ValueError, match="mapping"):
        osem_geometry_from_dict({"sensors": {}})


def test_bad_error_matrices(geo, cfg):
    with pytest.raises(ValueError, match="6 x 6"):
        geo.sensing_matrix(np.zeros((5, 6)))
    with pytest.raises(ValueError, match="non-finite"):
        geo.actuation_matrix(np.full((6, 6), np.inf))
    with pytest.raises(ValueError, match="singular"):
        geo.sensing_matrix(-np.eye(6))
    with pytest.raises(ValueError, match=">= 0"):
        uniform_matrix_error(0, -0.1)
    c = copy.deepcopy(cfg)
    c["errors"] = {"sensing": {"peak": 0.1}}
    with pytest.raises(ValueError, match="uniform_peak"):
        osem_geometry_from_dict(c)


def test_wrong_names_and_shapes_direct():
    # names are per suspension (six unique ones), not only the quad's F1 .. SD
    with pytest.raises(ValueError, match="OSEM names must be unique"):
        OsemGeometry(np.zeros((6, 3)), np.eye(3)[[0] * 6], names=["F1"] * 6)
    with pytest.raises(ValueError, match="OSEM names must be six"):
        OsemGeometry(np.zeros((6, 3)), np.eye(3)[[0] * 6], names=list("ABCDE"))
    with pytest.raises(ValueError, match="OSEM names must be a letter"):
        OsemGeometry(np.zeros((6, 3)), np.eye(3)[[0] * 6], names=["F.1", "B", "C", "D", "E", "F"])
    with pytest.raises(ValueError, match=r"shape \(6, 3\)"):
        OsemGeometry(np.zeros((5, 3)), np.zeros((5, 3)))


def test_load_error_names_file(tmp_path, cfg):
    bad = _with(cfg, "LF", axis=[0.0, 0.0, 0.0])
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(bad))
    with pytest.raises(ValueError, match="bad.yaml.*LF.*zero"):
        load_osem_geometry(p)
