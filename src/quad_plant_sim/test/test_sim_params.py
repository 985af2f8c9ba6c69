"""The simulator node's parameter table and checks (quad_plant_sim.sim_params), no ROS."""

import pytest

from quad_plant_sim.sim_params import (DISTURBANCE, FAULT, READ_ONLY, RUNTIME, check_runtime,
                                       check_static)


def defaults(**kw):
    """Every parameter at its default, as the node reads them (an empty list as None)."""
    p = {n: (None if d is list else d) for n, (d, _) in {**READ_ONLY, **RUNTIME}.items()}
    p.update(kw)
    return p


def test_defaults_pass_and_the_groups_are_runtime_parameters():
    assert check_static(defaults()) is None
    assert check_static(defaults(kicks=["1:L:1e-3"], mode="realtime")) is None
    assert set(DISTURBANCE) | set(FAULT) < set(RUNTIME)
    assert not set(READ_ONLY) & set(RUNTIME)


@pytest.mark.parametrize("bad, reason", [
    (dict(mode="fast"), "mode must be one of ('lockstep', 'realtime'), got 'fast'"),
    (dict(realtime_clock="sundial"), "realtime_clock must be one of ('thread', 'timer')"),
    (dict(sample_rate_hz=256), "sample_rate_hz must be a finite number > 0 Hz, got 256"),
    (dict(sample_rate_hz=-5.0), "sample_rate_hz must be a finite number > 0 Hz, got -5.0"),
    (dict(duration_s=float("inf")), "duration_s must be finite and >= 0 s, got inf"),
    (dict(lockstep_timeout_s=0.0), "lockstep_timeout_s must be finite and > 0 s, got 0.0"),
    (dict(start_wait_s=-1.0), "start_wait_s must be finite and > 0 s"),
    (dict(clock_period_s=-0.1), "clock_period_s must be finite and >= 0 s"),
    (dict(lockstep_peers=-1), "lockstep_peers must be >= 0, got -1"),
    (dict(wait_for_event_readers=-2), "wait_for_event_readers must be >= 0, got -2"),
    (dict(history_depth=0), "history_depth must be >= 1, got 0"),
    (dict(truth_decimation=0), "truth_decimation must be >= 1, got 0"),
    (dict(kicks=["1:L"]), "must have the form T:DOF:SIZE[:KIND]"),
    (dict(fault_channel="F9"), "fault_channel must be '' or one of"),
])
def test_static_reasons(bad, reason):
    assert reason in check_static(defaults(**bad))


def test_static_reports_the_first_problem_in_order():
    assert check_static(defaults(history_depth=0, mode="x")).startswith("mode")
    assert check_static(defaults(kicks=["x"], truth_decimation=0)).startswith("truth")
    assert "form" in check_static(defaults(kicks=["1:L"], fault_channel="F9"))


@pytest.mark.parametrize("change, reason", [
    (dict(kick="Q:1.0"), "unknown DOF"),
    (dict(kick="L:abc"), "not a number"),
    (dict(fault_channel="F9"), "fault_channel"),
    (dict(fault_amplitude_m=-1.0), "fault_amplitude_m must be finite and >= 0 m, got -1.0"),
    (dict(fault_amplitude_m=float("nan")), "fault_amplitude_m"),
    (dict(fault_frequency_hz=-3.0), "fault_frequency_hz must be finite and >= 0 Hz, got -3.0"),
    (dict(ground_scale=-1.0), "ground_scale must be finite and >= 0, got -1.0"),
    (dict(sensor_noise_scale=float("nan")), "sensor_noise_scale"),
    # the order of the checks: kick, fault channel and amplitude, scales, fault frequency
    (dict(fault_frequency_hz=-1.0, ground_scale=-1.0), "ground_scale"),
    (dict(ground_scale=-1.0, fault_amplitude_m=-1.0), "fault_amplitude_m"),
])
def test_runtime_reasons(change, reason):
    assert reason in check_runtime(change)


def test_runtime_accepts_good_changes_and_ignores_others():
    assert check_runtime({}) is None
    assert check_runtime(dict(kick="Y:2e-6:step", fault_channel="SD", fault_amplitude_m=1e-3,
                              fault_frequency_hz=0.0, ground=False, ground_scale=0.0)) is None
    assert check_runtime(dict(kick="", fault_channel="")) is None
    assert check_runtime(dict(mode="anything")) is None
