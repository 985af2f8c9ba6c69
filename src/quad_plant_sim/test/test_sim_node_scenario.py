"""Kick / switch specifications and the kick schedule (pure, no ROS)."""

import pytest

from quad_plant_sim.scenario import Kick, KickSchedule, parse_kick, parse_switch


def test_parse_kick_forms():
    assert parse_kick("20:L:1e-3") == Kick(20.0, "L", 1e-3, "impulse")
    assert parse_kick(" 2.5 : Y : -2 : step ") == Kick(2.5, "Y", -2.0, "step")
    assert parse_kick("V:1e-4", timed=False) == Kick(None, "V", 1e-4, "impulse")
    assert parse_kick("20:L:1e-3").to_event() == {
        "type": "kick", "t": 20.0, "dof": "L", "size": 1e-3, "kind": "impulse", "stage": "M0"}


@pytest.mark.parametrize("spec, match", [
    ("L:1e-3", "form"), ("1:2:3:4:5", "form"), ("1:Q:1", "unknown DOF"),
    ("x:L:1", "not a number"), ("1:L:nan", "finite"), ("-1:L:1", ">= 0"),
    ("1:L:1:twist", "unknown kick kind"), (3.0, "string"),
])
def test_parse_kick_errors(spec, match):
    with pytest.raises(ValueError, match=match):
        parse_kick(spec)


def test_parse_switch():
    assert parse_switch("60:modal") == (60.0, "modal")
    for bad, match in [("modal", "T:LAW"), ("a:modal", "not a number"), ("-3:off", ">= 0"),
                       ("3:", "names no law")]:
        with pytest.raises(ValueError, match=match):
            parse_switch(bad)


def test_schedule_rounds_to_the_nearest_sample():
    s = KickSchedule(["1.0:L:1", "1.0:T:2", "0.0021:V:3"], fs=512.0)
    assert [k.dof for k in s.due(512)] == ["L", "T"]
    assert [k.dof for k in s.due(1)] == ["V"]       # 0.0021 * 512 = 1.08 -> 1
    assert s.due(2) == []
    with pytest.raises(ValueError, match="no time"):
        KickSchedule([Kick(None, "L", 1.0)], 512.0)
