"""Tests of the plant simulator core (quad_plant_sim.simulator).

Most tests use a small fixture: one rigid body (stage M0, 6 DOF) on springs to the
suspension point, with diagonal mass and stiffness, so every DOF is an independent
damped oscillator with closed-form responses. The last tests use the real quad model.
"""

import math
from pathlib import Path
from types import SimpleNamespace

import control
import numpy as np
import pytest
import scipy.signal

from quad_msgs_tools.conventions import DOFS, suspoint_channels
from quad_plant_sim.noise import NoiseGenerator, osem_noise_asd, suspoint_asd
from quad_plant_sim.osem import load_osem_geometry
from quad_plant_sim.simulator import OsemFault, PlantSimulator

CONFIG = Path(__file__).resolve().parents[3] / "config"
FS = 256.0

# Fixture body: M0's mass and inertias (quad-parameters.md); each DOF its own frequency.
MASS = np.array([22.11, 22.11, 22.11, 0.4558, 0.0712, 0.4547])
F0 = np.array([0.7, 0.9, 2.3, 1.7, 1.1, 0.6])     # [Hz]
ZETA = 0.01


class OscillatorModel:
    """Six uncoupled damped oscillators with the SuspensionModel interface."""

    def __init__(self, cage=None):
        self.stages = ("M0",)
        self.dof_names = [f"M0.{d}" for d in DOFS]
        self.suspoint_names = suspoint_channels()
        self.n = 6
        w = 2 * np.pi * F0
        self.M = np.diag(MASS)
        self.K = np.diag(MASS * w ** 2)
        self.C = np.diag(2 * ZETA * w * MASS)
        # Springs to the cage (rigid with the suspension point): the static response to
        # suspension-point motion x_sp is the cage motion there, cage @ x_sp.
        self.G = self.K @ (np.eye(6) if cage is None else cage)

    def state_space(self, inputs=None, outputs=None):
        inputs = inputs or self.dof_names + self.suspoint_names
        outputs = outputs or self.dof_names
        s_in = np.zeros((6, len(inputs)))
        for k, name in enumerate(inputs):
            if name in self.dof_names:
                s_in[self.dof_names.index(name), k] = 1.0
            else:
                s_in[:, k] = self.G[:, self.suspoint_names.index(name)]
        s_out = np.zeros((len(outputs), 6))
        for k, name in enumerate(outputs):
            s_out[k, self.dof_names.index(name)] = 1.0
        minv = np.linalg.inv(self.M)
        a = np.block([[np.zeros((6, 6)), np.eye(6)], [-minv @ self.K, -minv @ self.C]])
        b = np.vstack([np.zeros((6, len(inputs))), minv @ s_in])
        c = np.hstack([s_out, np.zeros((len(outputs), 6))])
        states = self.dof_names + [f"{x}.vel" for x in self.dof_names]
        return SimpleNamespace(A=a, B=b, C=c, D=np.zeros((len(outputs), len(inputs))),
                               state_names=states, input_names=list(inputs),
                               output_names=list(outputs))

    def discretize(self, fs, inputs=None, outputs=None):
        ss = self.state_space(inputs, outputs)
        ad, bd, cd, dd, dt = scipy.signal.cont2discrete((ss.A, ss.B, ss.C, ss.D), 1 / fs)
        return SimpleNamespace(A=ad, B=bd, C=cd, D=dd, dt=dt, state_names=ss.state_names,
                               input_names=ss.input_names, output_names=ss.output_names)


@pytest.fixture(scope="module")
def geo():
    return load_osem_geometry(CONFIG / "quad_osems.yaml")


@pytest.fixture(scope="module")
def fixture_model():
    return OscillatorModel()


def quiet(model, geo, **kw):
    return PlantSimulator(model, geo, FS, seed=1, ground=False, sensor_noise=False, **kw)


def impulse_closed_form(t, dof, J):
    """Displacement of a damped oscillator after an impulse J at t = 0."""
    w0 = 2 * np.pi * F0[dof]
    wd = w0 * np.sqrt(1 - ZETA ** 2)
    return J / (MASS[dof] * wd) * np.exp(-ZETA * w0 * t) * np.sin(wd * t)


def step_closed_form(t, dof, F):
    """Displacement of a damped oscillator under a force F switched on at t = 0."""
    w0 = 2 * np.pi * F0[dof]
    wd = w0 * np.sqrt(1 - ZETA ** 2)
    x_static = F / (MASS[dof] * w0 ** 2)
    return x_static * (1 - np.exp(-ZETA * w0 * t) * (
        np.cos(wd * t) + ZETA / np.sqrt(1 - ZETA ** 2) * np.sin(wd * t)))


# ------------------------------------------------------------------ fixture model

def test_at_rest_reads_zero(fixture_model, geo):
    sim = quiet(fixture_model, geo)
    y, truth = sim.output()
    assert y.shape == (6,) and truth.shape == (6,)
    assert not y.any() and not truth.any()
    assert sim.truth_names == fixture_model.dof_names and sim.k == 0 and sim.t == 0.0


@pytest.mark.parametrize("dof", range(6))
def test_impulse_kick_matches_closed_form(fixture_model, geo, dof):
    """Velocity-increment kick: samples equal the continuous impulse response.

    Both are exact; the only difference is roundoff accumulated over 2560 products with
    A (~1e-13 relative), so 1e-9 of the peak is a safe bound.
    """
    J = 1e-3
    sim = quiet(fixture_model, geo)
    sim.kick(DOFS[dof], J)
    y0, x0 = sim.output()
    assert not x0.any()                     # positions do not jump at the kick sample
    _, X = sim.run_open_loop(2560)
    t = np.arange(2560) / FS
    ref = impulse_closed_form(t, dof, J)
    np.testing.assert_allclose(X[:, dof], ref, rtol=0, atol=1e-9 * np.abs(ref).max())
    others = np.delete(X, dof, axis=1)
    assert not others.any()


def test_step_kick_matches_closed_form(fixture_model, geo):
    sim = quiet(fixture_model, geo)
    sim.kick("V", 2.0, kind="step")
    _, X = sim.run_open_loop(1024)
    ref = step_closed_form(np.arange(1024) / FS, 2, 2.0)
    np.testing.assert_allclose(X[:, 2], ref, rtol=0, atol=1e-9 * np.abs(ref).max())
    np.testing.assert_allclose(sim.step_forces, [0, 0, 2.0, 0, 0, 0])
    sim.kick("M0.V", 1.0, kind="step")                    # steps add up
    np.testing.assert_allclose(sim.step_forces[2], 3.0)
    sim.clear_steps()
    assert not sim.step_forces.any()


def test_coil_drive_is_zoh_and_goes_through_geometry(fixture_model, geo):
    """A pure-yaw torque commanded through the actuation matrix: exact ZOH step response
    in Y only; the drive of sample k shows first at k + 1."""
    tau = 0.02
    u = geo.actuation_matrix() @ np.array([0, 0, 0, 0, 0, tau])
    sim = quiet(fixture_model, geo)
    y0, _ = sim.output()
    sim.step(u)
    y0_again, _ = sim.output()
    assert y0_again.any() and not y0.any()
    sim.reset()
    Y, X = sim.run_open_loop(2000, coil_forces=u)
    ref = step_closed_form(np.arange(2000) / FS, 5, tau)
    np.testing.assert_allclose(X[:, 5], ref, rtol=0, atol=1e-9 * np.abs(ref).max())
    assert np.abs(X[:, :5]).max() < 1e-12 * np.abs(ref).max()
    np.testing.assert_allclose(Y, X @ geo.euler_to_osem().T, atol=1e-20)


def test_sensor_noise_streams_are_the_seeded_generators(fixture_model, geo):
    """Noise of OSEM i is the generator seeded SeedSequence(seed, spawn_key=(i,)),
    started at its documented offset i * H // 12."""
    sim = PlantSimulator(fixture_model, geo, FS, seed=4, ground=False, sensor_noise=True,
                         sensor_noise_scale=2.0)
    Y, X = sim.run_open_loop(3000)
    noise = Y - X @ geo.euler_to_osem().T
    for i in range(6):
        g = NoiseGenerator(osem_noise_asd, FS, np.random.SeedSequence(4, spawn_key=(i,)),
                           offset=(i * sim._gen_osem[i].hop) // 12)
        np.testing.assert_array_equal(noise[:, i], 2.0 * g.next(3000))
    # Ground streams likewise (SP.L .. SP.Y are streams 6 .. 11), times the scale.
    sim = PlantSimulator(fixture_model, geo, FS, seed=4, ground_scale=0.5)
    sp = []
    for _ in range(700):
        sp.append(sim.suspoint())
        sim.step(np.zeros(6))
    sp = np.array(sp)
    for i, d in enumerate(DOFS):
        g = NoiseGenerator(lambda f, d=d: suspoint_asd(f, d), FS,
                           np.random.SeedSequence(4, spawn_key=(6 + i,)),
                           offset=((6 + i) * sim._gen_sp[i].hop) // 12)
        np.testing.assert_array_equal(sp[:, i], 0.5 * g.next(700))
    # Independent: first differences (dominated by the flat 7e-11 above 10 Hz, 3000
    # nearly independent samples, sd of a correlation ~0.02) are uncorrelated.
    c = np.corrcoef(np.diff(noise, axis=0).T)
    assert np.abs(c[~np.eye(6, dtype=bool)]).max() < 0.1


def test_deterministic_any_noise_block(fixture_model, geo):
    runs = []
    for block in (1, 7, 256, 1000):
        sim = PlantSimulator(fixture_model, geo, FS, seed=9, noise_block=block)
        sim.kick("L", 1e-3)
        runs.append(sim.run_open_loop(1500))
        sim.reset()
        sim.kick("L", 1e-3)
        np.testing.assert_array_equal(sim.run_open_loop(1500)[0], runs[-1][0])
    for Y, X in runs[1:]:
        np.testing.assert_array_equal(Y, runs[0][0])
        np.testing.assert_array_equal(X, runs[0][1])
    other = PlantSimulator(fixture_model, geo, FS, seed=10).run_open_loop(1500)
    assert not np.allclose(other[0], runs[0][0])


def test_ground_starts_quasi_static_and_cage_reference(geo):
    """With ground on, the body starts on the ground's static response and follows it;
    cage-referenced OSEMs then read the (small) relative motion only."""
    lam = geo.cage_motion_matrix()
    fixture_model = OscillatorModel(cage=lam)
    sim = PlantSimulator(fixture_model, geo, FS, seed=2, sensor_noise=False)
    sp0 = sim.suspoint()
    _, x0 = sim.output()
    np.testing.assert_allclose(x0, lam @ sp0, rtol=1e-9)   # static response = cage motion
    Y, X = sim.run_open_loop(4096)
    sim_in = PlantSimulator(fixture_model, geo, FS, seed=2, sensor_noise=False,
                            osem_reference="inertial")
    Yi, Xi = sim_in.run_open_loop(4096)
    np.testing.assert_array_equal(X, Xi)
    np.testing.assert_allclose(Yi, X @ geo.euler_to_osem().T, atol=1e-20)
    # relative readings are much smaller than absolute ones (ground mostly < 0.1 Hz)
    assert np.std(Y) < 0.05 * np.std(Yi)
    # explicit reading: T @ (x_M0 - Lambda x_sp)
    sim.reset()
    y, x = sim.output()
    expect = geo.euler_to_osem() @ (x - geo.cage_motion_matrix() @ sim.suspoint())
    np.testing.assert_allclose(y, expect, atol=1e-19)


def test_settings_after_reset_count_for_the_start(fixture_model, geo):
    """The quasi-static start uses the disturbance settings at the first sample, so a
    node that resets and then applies ground=False starts at rest."""
    sim = PlantSimulator(fixture_model, geo, FS, seed=2, sensor_noise=False)
    sim.reset()
    sim.ground = False
    y, x = sim.output()
    assert not x.any() and not y.any()
    _, X = sim.run_open_loop(100)
    assert not X.any()
    ref = PlantSimulator(fixture_model, geo, FS, seed=2, sensor_noise=False).state
    sim.reset()
    sim.set_disturbance(ground=True, ground_scale=2.0)
    np.testing.assert_allclose(sim.state, 2.0 * ref, rtol=1e-12)


def test_disturbance_changes_mid_block_take_effect_at_once(fixture_model, geo):
    """The ground and noise terms are computed per noise block; a change in the middle
    of a block (setters, set_disturbance, step kicks) applies from the next sample,
    exactly as with a block of one sample (terms recomputed every sample)."""
    runs = []
    for block in (1, 256):
        sim = PlantSimulator(fixture_model, geo, FS, seed=5, noise_block=block)
        Y, X = [], []
        for k in range(700):
            if k == 100:
                sim.sensor_noise_scale = 3.0
            if k == 200:
                sim.set_disturbance(ground=False)
            if k == 300:
                sim.kick("P", 1e-3, "step")
            if k == 400:
                sim.set_disturbance(ground=True, ground_scale=0.5, sensor_noise=False)
            if k == 500:
                sim.clear_steps()
            y, x = sim.output()
            Y.append(y)
            X.append(x)
            sim.step(np.full(6, 1e-4))
        runs.append((np.array(Y), np.array(X)))
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)
    # the first change shows in the very sample it was made at, not at the block's end
    ref = PlantSimulator(fixture_model, geo, FS, seed=5)
    Y_ref = np.array([ref.run_closed_loop(SimpleNamespace(step=lambda y: np.full(6, 1e-4)),
                                          101)[0]])[0]
    Y = runs[1][0]
    np.testing.assert_array_equal(Y[:100], Y_ref[:100])
    assert np.all(Y[100] != Y_ref[100])


def test_ground_switch_keeps_streams_aligned(fixture_model, geo):
    a = PlantSimulator(fixture_model, geo, FS, seed=3)
    b = PlantSimulator(fixture_model, geo, FS, seed=3)
    sp_a, sp_b = [], []
    for k in range(600):
        if k == 100:
            b.ground = False
        if k == 300:
            b.set_disturbance(ground=True, ground_scale=2.0)
        sp_a.append(a.suspoint())
        sp_b.append(b.suspoint())
        a.step(np.zeros(6))
        b.step(np.zeros(6))
    sp_a, sp_b = np.array(sp_a), np.array(sp_b)
    np.testing.assert_array_equal(sp_b[:100], sp_a[:100])
    assert not sp_b[100:300].any()
    np.testing.assert_array_equal(sp_b[300:], 2.0 * sp_a[300:])
    b.sensor_noise = False
    y, x = b.output()
    np.testing.assert_allclose(
        y, geo.euler_to_osem() @ (x - geo.cage_motion_matrix() @ b.suspoint()), atol=1e-19)


def test_closed_loop_helper_matches_manual_loop(fixture_model, geo):
    class Damper:
        """Velocity damping of each OSEM by a backward difference (duck-typed law)."""

        def __init__(self):
            self.prev = None

        def step(self, y):
            v = np.zeros(6) if self.prev is None else (y - self.prev) * FS
            self.prev = y.copy()
            return -5.0 * v

    sim = PlantSimulator(fixture_model, geo, FS, seed=5)
    sim.kick("Y", 1e-3)
    Y, U, X = sim.run_closed_loop(Damper(), 2000)
    sim.reset()
    sim.kick("Y", 1e-3)
    ctrl = Damper()
    for j in range(2000):
        y, x = sim.output()
        np.testing.assert_array_equal(y, Y[j])
        np.testing.assert_array_equal(x, X[j])
        u = ctrl.step(y)
        np.testing.assert_array_equal(u, U[j])
        sim.step(u)


def test_reset_with_state(fixture_model, geo):
    sim = quiet(fixture_model, geo)
    x0 = np.zeros(12)
    x0[4] = 1e-6
    sim.reset(state=x0)
    _, truth = sim.output()
    assert truth[4] == 1e-6
    np.testing.assert_array_equal(sim.state, x0)
    with pytest.raises(ValueError, match="12 finite"):
        sim.reset(state=np.zeros(11))


@pytest.mark.parametrize("bad, match", [
    (np.zeros(5), "shape"),
    (np.zeros((6, 1)), "shape"),
    ([0, 0, np.nan, 0, 0, 0], r"not finite for \['F3'\]"),
    ([0, 0, 0, 0, np.inf, 0], r"not finite for \['RT'\]"),
    (["a"] * 6, "6 numbers"),
    (None, "shape"),
])
def test_bad_drive_rejected_state_untouched(fixture_model, geo, bad, match):
    sim = PlantSimulator(fixture_model, geo, FS, seed=1)
    sim.kick("L", 1e-3)
    sim.step(np.ones(6) * 1e-3)
    x, k, y = sim.state, sim.k, sim.output()[0]
    with pytest.raises(ValueError, match=match):
        sim.step(bad)
    np.testing.assert_array_equal(sim.state, x)
    assert sim.k == k
    np.testing.assert_array_equal(sim.output()[0], y)


def test_bad_kicks_and_settings_rejected(fixture_model, geo):
    sim = PlantSimulator(fixture_model, geo, FS, seed=1)
    x = sim.state
    with pytest.raises(ValueError, match="unknown kick DOF"):
        sim.kick("X", 1.0)
    with pytest.raises(ValueError, match="unknown kick DOF"):
        sim.kick("L3.P", 1.0)             # the fixture has one stage
    with pytest.raises(ValueError, match="kind"):
        sim.kick("L", 1.0, kind="ramp")
    with pytest.raises(ValueError, match="finite"):
        sim.kick("L", np.nan)
    with pytest.raises(ValueError, match="number"):
        sim.kick("L", "big")
    np.testing.assert_array_equal(sim.state, x)
    assert not sim.step_forces.any()
    with pytest.raises(ValueError, match="ground_scale"):
        sim.set_disturbance(sensor_noise=False, ground_scale=-1.0)
    assert sim.sensor_noise is True                       # nothing applied
    with pytest.raises(ValueError, match="True or False"):
        sim.ground = "yes"
    with pytest.raises(ValueError, match="sensor_noise_scale"):
        sim.sensor_noise_scale = np.inf
    assert sim.ground is True and sim.sensor_noise_scale == 1.0


def test_bad_blocks_rejected_nothing_run(fixture_model, geo):
    sim = PlantSimulator(fixture_model, geo, FS, seed=1)
    U = np.zeros((10, 6))
    U[7, 2] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        sim.run_block(U)
    with pytest.raises(ValueError, match=r"\(m, 6\)"):
        sim.run_block(np.zeros((10, 5)))
    with pytest.raises(ValueError, match="integer"):
        sim.run_open_loop(2.5)
    assert sim.k == 0


def test_bad_construction(fixture_model, geo):
    with pytest.raises(ValueError, match="sample rate"):
        PlantSimulator(fixture_model, geo, 0.0)
    with pytest.raises(ValueError, match="seed"):
        PlantSimulator(fixture_model, geo, FS, seed=-1)
    with pytest.raises(ValueError, match="osem_reference"):
        PlantSimulator(fixture_model, geo, FS, osem_reference="table")
    with pytest.raises(ValueError, match="ground_scale"):
        PlantSimulator(fixture_model, geo, FS, ground_scale=-2)
    with pytest.raises(ValueError, match="suspoint.model"):
        PlantSimulator(fixture_model, geo, FS, noise_config={
            "osem": {"knots": [[1, 1e-10], [2, 1e-10]]}, "synthesis": {"segment_duration_s": 8},
            "suspoint": {"model": "guess"}})


# ------------------------------------------------------------------ OSEM fault

def test_fault_values_are_the_closed_form_at_given_samples():
    a, f = 2e-3, 4.0
    fault = OsemFault("F2", a, f)
    # quarter periods at 256 Hz: k = 16 is sin(pi/2) exactly, k = 48 sin(3 pi / 2)
    assert fault.value(0, FS) == 0.0
    assert fault.value(16, FS) == a and fault.value(48, FS) == -a
    for k in (1, 7, 21, 255, 1000, 123457):
        assert fault.value(k, FS) == a * math.sin(2 * math.pi * f * k / FS)
    k = np.arange(5000)
    np.testing.assert_allclose([fault.value(j, FS) for j in k],
                               a * np.sin(2 * np.pi * f * k / FS), rtol=0, atol=1e-15)


def test_inactive_fault_changes_nothing():
    y = np.arange(6.0) * 1e-7
    for fault in (OsemFault(), OsemFault("", 1e-3, 3.0), OsemFault("SD", 0.0, 3.0),
                  OsemFault(None, 1e-3, 3.0)):
        assert not fault.active and fault.value(17, FS) == 0.0
        assert fault.apply(y.copy(), 17, FS).tobytes() == y.tobytes()
    assert OsemFault("SD", 1e-3, 0.0).active       # a constant 0 is still "on"
    assert OsemFault("SD", 1e-3, 0.0).value(99, FS) == 0.0


@pytest.mark.parametrize("kw, match", [
    (dict(channel="F9"), "fault_channel"), (dict(channel=3), "fault_channel"),
    (dict(amplitude_m=-1e-3), "fault_amplitude_m"),
    (dict(amplitude_m=float("nan")), "fault_amplitude_m"),
    (dict(amplitude_m="big"), "fault_amplitude_m"),
    (dict(frequency_hz=-1.0), "fault_frequency_hz"),
    (dict(frequency_hz=float("inf")), "fault_frequency_hz"),
])
def test_bad_fault_rejected_and_the_old_one_kept(fixture_model, geo, kw, match):
    sim = quiet(fixture_model, geo)
    sim.set_fault("LF", 1e-6, 1.0)
    with pytest.raises(ValueError, match=match):
        sim.set_fault(**{"channel": "SD", "amplitude_m": 1e-3, "frequency_hz": 3.0, **kw})
    assert sim.fault == OsemFault("LF", 1e-6, 1.0)


def test_fault_is_added_to_the_reading_only(fixture_model, geo):
    """With noise and ground on: the faulted channel gets exactly a sin(2 pi f k / fs)
    on top of the clean twin's reading, the other channels and the truth are the same bits."""
    clean = PlantSimulator(fixture_model, geo, FS, seed=4)
    faulty = PlantSimulator(fixture_model, geo, FS, seed=4)
    faulty.set_fault("SD", 1e-3, 10.0)
    u = np.full(6, 1e-3)
    Y0, X0 = clean.run_open_loop(600, u)
    Y1, X1 = faulty.run_open_loop(600, u)
    k = np.arange(600)
    expected = Y0.copy()
    expected[:, 5] += [1e-3 * math.sin(2 * math.pi * 10.0 * j / FS) for j in k]
    np.testing.assert_array_equal(Y1, expected)
    np.testing.assert_array_equal(X1, X0)
    np.testing.assert_array_equal(faulty.state, clean.state)
    np.testing.assert_allclose(Y1[:, 5] - Y0[:, 5], 1e-3 * np.sin(2 * np.pi * 10 * k / FS),
                               rtol=0, atol=1e-15)


def test_fault_phase_follows_the_sample_index_and_survives_reset(fixture_model, geo):
    sim = quiet(fixture_model, geo)
    sim.run_open_loop(100)
    sim.set_fault("F1", 1e-3, 3.0)          # switched on at sample 100: phase of k = 100
    y, _ = sim.output()
    assert y[0] == 1e-3 * math.sin(2 * math.pi * 3.0 * 100 / FS) and not y[1:].any()
    sim.reset()
    y, _ = sim.output()
    assert sim.fault.active and y[0] == 0.0      # k = 0 again
    sim.step(np.zeros(6))
    assert sim.output()[0][0] == 1e-3 * math.sin(2 * math.pi * 3.0 / FS)
    sim.set_fault("", 0.0, 0.0)
    assert not sim.output()[0].any()


def test_offline_closed_loop_reproduces_an_injected_fault(fixture_model, geo):
    """The core's fault in a closed loop equals adding it to the reading outside the
    plant before the controller sees it (the simulator node's former injection)."""
    def law(y):
        return -50.0 * y

    class Law:
        step = staticmethod(law)

    sim = PlantSimulator(fixture_model, geo, FS, seed=6)
    sim.set_fault("RT", 5e-4, 3.0)
    sim.kick("R", 1e-4)
    Y, U, X = sim.run_closed_loop(Law(), 1500)
    ref = PlantSimulator(fixture_model, geo, FS, seed=6)
    ref.kick("R", 1e-4)
    for k in range(1500):
        y, x = ref.output()
        y = np.array(y, dtype=float)
        y[4] += 5e-4 * math.sin(2 * math.pi * 3.0 * k / FS)
        np.testing.assert_array_equal(y, Y[k])
        np.testing.assert_array_equal(x, X[k])
        ref.step(law(y))
    clean = PlantSimulator(fixture_model, geo, FS, seed=6)
    clean.kick("R", 1e-4)
    assert not np.array_equal(clean.run_closed_loop(Law(), 1500)[1], U)   # the fault acted


# ------------------------------------------------------------------- quad model

@pytest.fixture(scope="module")
def quad():
    from quad_plant_sim.model import build_quad_model
    return build_quad_model()


@pytest.mark.parametrize("channel, watch", [("M0.L", ["M0.L", "L3.L", "L3.P"]),
                                            ("L3.P", ["L3.P", "M0.P", "L2.L"])])
def test_quad_impulse_matches_continuous_response(quad, geo, channel, watch):
    """Kick vs python-control's continuous impulse response of the model.

    python-control propagates the continuous system with its own matrix exponential;
    both are exact up to roundoff, which grows with the number of steps (2048 here) and
    the Q = 1e6 modes' near-unit eigenvalues: 1e-9 of each channel's peak is a bound
    with wide margin (the observed difference is ~1e-14 of the peak). A kick realised
    as a force J*fs over one sample instead differs by O(dt) (checked below for M0.L:
    3 % of the peak at 256 Hz), so the bound discriminates between the two.
    """
    J = 1e-2
    sim = PlantSimulator(quad, geo, FS, seed=0, ground=False, sensor_noise=False)
    dof = channel.split(".")[1] if channel.startswith("M0.") else channel
    sim.kick(dof, J)
    _, X = sim.run_open_loop(2048)
    t = np.arange(2048) / FS
    sys = quad.to_control(inputs=[channel], outputs=watch)
    resp = control.impulse_response(sys, T=t)
    ref = J * np.atleast_2d(np.squeeze(resp.outputs))
    for i, name in enumerate(watch):
        got = X[:, sim.truth_names.index(name)]
        peak = np.abs(ref[i]).max()
        assert peak > 0
        np.testing.assert_allclose(got, ref[i], rtol=0, atol=1e-9 * peak)
    if channel == "M0.L":
        sim.reset()
        U = np.zeros((2048, 6))
        U[0] = geo.actuation_matrix() @ np.array([J * FS, 0, 0, 0, 0, 0])
        _, Xf = sim.run_block(U)
        err = np.abs(Xf[:, sim.truth_names.index("M0.L")] - ref[0]).max()
        assert err > 1e-3 * np.abs(ref[0]).max()


def test_quad_coil_wrench_reaches_top_mass(quad, geo):
    """One step of a pure-V drive through the actuation matrix moves M0.V first and
    leaves L/P/T/R/Y at zero (the quad's V/Y block is decoupled from the rest)."""
    sim = PlantSimulator(quad, geo, FS, seed=0, ground=False, sensor_noise=False)
    u = geo.actuation_matrix() @ np.array([0, 0, 1.0, 0, 0, 0])
    _, X = sim.run_open_loop(256, coil_forces=u)
    v = [sim.truth_names.index(f"{s}.V") for s in quad.stages]
    others = [i for i in range(len(sim.truth_names)) if i not in v]
    assert X[-1, v[0]] > 0
    assert np.abs(X[:, others]).max() < 1e-9 * np.abs(X[:, v]).max()


def test_quad_with_noise_runs_deterministically(quad, geo):
    a = PlantSimulator(quad, geo, 512.0, seed=21)
    b = PlantSimulator(quad, geo, 512.0, seed=21, noise_block=33)
    Ya, Xa = a.run_open_loop(1024)
    Yb, Xb = b.run_open_loop(1024)
    np.testing.assert_array_equal(Ya, Yb)
    np.testing.assert_array_equal(Xa, Xb)
    assert Xa.shape == (1024, 24) and np.all(np.isfinite(Xa))


def test_quad_quasi_static_start_and_relative_readings(quad, geo):
    """The quad starts on K^-1 G x_sp[0] (every stage follows a ground translation
    rigidly; a table tilt leaves the chain hanging plumb); the readings are
    T @ (x_M0 - Lambda x_sp) without sensor noise."""
    sim = PlantSimulator(quad, geo, 512.0, seed=8, sensor_noise=False)
    sp = sim.suspoint()
    _, x0 = sim.output()
    np.testing.assert_allclose(x0, np.linalg.solve(quad.K, quad.G @ sp), rtol=1e-6,
                               atol=1e-9 * np.abs(x0).max())
    Y, X = sim.run_open_loop(64)
    sim.reset()
    lam, T = geo.cage_motion_matrix(), geo.euler_to_osem()
    for j in range(64):
        np.testing.assert_allclose(Y[j], T @ (X[j, :6] - lam @ sim.suspoint()), rtol=0,
                                   atol=1e-18)
        sim.step(np.zeros(6))
