"""Tests of quad_msgs_tools.messages: name mapping, errors, stamps, JSON, diagnostics."""

import math

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from quad_msgs_tools.bag import decode_cdr, typestore
from quad_msgs_tools.conventions import OSEM_NAMES
from quad_msgs_tools.messages import (
    JointStateBatchDecoder, MessageError, array_to_jointstate, array_to_wrench,
    diagnostic_array, diagnostic_status, diagnostic_values, json_to_string, jointstate_to_array,
    nonfinite_channels, ns_to_stamp, sec_to_stamp, stamp_to_ns, stamp_to_sec, string_to_json,
    wrench_to_array)


def _js(names, position=(), effort=()):
    m = JointState()
    m.name = list(names)
    m.position = list(position)
    m.effort = list(effort)
    return m


def test_order_independent_roundtrip():
    v = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    m = array_to_jointstate(v, OSEM_NAMES, field="effort", stamp_ns=1_500_000_001)
    assert list(m.position) == [] and list(m.effort) == v.tolist()
    shuffled = _js(["SD", "F1", "RT", "F2", "LF", "F3"], position=[6, 1, 5, 2, 4, 3])
    np.testing.assert_array_equal(jointstate_to_array(shuffled, OSEM_NAMES), v)
    np.testing.assert_array_equal(jointstate_to_array(m, OSEM_NAMES, "effort"), v)
    assert stamp_to_ns(m.header.stamp) == 1_500_000_001


@pytest.mark.parametrize("names,pos,match", [
    (["F1", "F2", "F3", "LF", "RT"], [0] * 5, "lacks channel"),
    (["F1", "F2", "F3", "LF", "RT", "SD", "XX"], [0] * 7, "unknown channel"),
    (["F1", "F1", "F3", "LF", "RT", "SD"], [0] * 6, "duplicate"),
    (list(OSEM_NAMES), [0] * 5, "5 values for 6 names"),
])
def test_bad_jointstate(names, pos, match):
    with pytest.raises(MessageError, match=match):
        jointstate_to_array(_js(names, pos), OSEM_NAMES)


def test_bad_field_and_shape():
    with pytest.raises(MessageError, match="unknown JointState field"):
        jointstate_to_array(_js(OSEM_NAMES, [0] * 6), OSEM_NAMES, "speed")
    with pytest.raises(MessageError, match="shape"):
        array_to_jointstate(np.zeros(5), OSEM_NAMES)
    with pytest.raises(MessageError, match="duplicate"):
        array_to_jointstate(np.zeros(2), ["a", "a"])


def test_nonfinite_reported_not_hidden():
    m = _js(OSEM_NAMES, [0, math.nan, 0, math.inf, 0, 0])
    v = jointstate_to_array(m, OSEM_NAMES)
    assert nonfinite_channels(v, OSEM_NAMES) == ["F2", "LF"]
    assert nonfinite_channels(np.zeros(6), OSEM_NAMES) == []


def test_stamps():
    st = ns_to_stamp(12_345_678_901)
    assert (st.sec, st.nanosec) == (12, 345_678_901)
    assert stamp_to_sec(st) == pytest.approx(12.345678901, abs=1e-12)
    assert stamp_to_ns(sec_to_stamp(0.001953125)) == 1_953_125
    with pytest.raises(MessageError, match="negative"):
        ns_to_stamp(-1)
    with pytest.raises(MessageError, match="not finite"):
        sec_to_stamp(math.nan)


def test_wrench_roundtrip():
    w = array_to_wrench([1, 2, 3, 4, 5, 6], stamp_ns=7)
    assert isinstance(w, WrenchStamped)
    np.testing.assert_array_equal(wrench_to_array(w), [1, 2, 3, 4, 5, 6])
    with pytest.raises(MessageError, match="6 values"):
        array_to_wrench([1, 2])


def test_json_string():
    s = json_to_string({"type": "kick", "t": 1.5, "dof": "L"})
    assert isinstance(s, String)
    assert string_to_json(s) == {"type": "kick", "t": 1.5, "dof": "L"}
    with pytest.raises(MessageError, match="strict JSON"):
        json_to_string({"x": math.nan})
    with pytest.raises(MessageError, match="does not hold JSON"):
        string_to_json(String(data="{not json"))
    with pytest.raises(MessageError, match="expected an object"):
        string_to_json(String(data="[1, 2]"))


def test_diagnostics():
    st = diagnostic_status("quad_sim", {"cycles": 10, "missed_cycles": 1, "rate_hz": 512.0},
                           level="WARN", message="late", hardware_id="/quad")
    arr = diagnostic_array([st], stamp_ns=2_000_000_000)
    assert arr.header.stamp.sec == 2
    vals, level = diagnostic_values(arr.status[0])
    assert level == 1 and vals == {"cycles": "10", "missed_cycles": "1", "rate_hz": "512.0"}
    with pytest.raises(MessageError, match="unknown diagnostic level"):
        diagnostic_status("x", level="BAD")


def _ser(m):
    return bytes(serialize_message(m))


def test_batch_decoder_fast_and_fallback():
    names = list(OSEM_NAMES)
    raws, expect = [], []
    for i in range(50):
        v = np.arange(6.0) + 10 * i
        m = array_to_jointstate(v, names, stamp_ns=1_000_000 * i)
        raws.append(_ser(m))
        expect.append(v)
    # a reordered message, a rosbags-serialized one, and a corrupt one
    odd = _js(names[::-1], position=expect[0][::-1])
    odd.header.stamp.nanosec = 5
    raws.append(_ser(odd))
    expect.append(expect[0])
    raws.append(b"\x00\x01\x00\x00garbage")
    dec = JointStateBatchDecoder(["SD"] + names[:5], "position",
                                 lambda b: decode_cdr(b, "sensor_msgs/msg/JointState"))
    stamps, vals, ok = dec.decode(raws)
    assert ok[:-1].all() and not ok[-1]
    assert dec.n_fallback == 2 and len(dec.errors) == 1
    want = np.array(expect)[:, [5, 0, 1, 2, 3, 4]]
    np.testing.assert_array_equal(vals[:-1], want)
    assert stamps[3] == 3_000_000 and stamps[50] == 5
    # bytes from the rosbags serializer (no rclpy padding) take the fast path too
    ts = typestore()
    rb = decode_cdr(raws[1], "sensor_msgs/msg/JointState")
    data = bytes(ts.serialize_cdr(ts.types["sensor_msgs/msg/JointState"](
        header=ts.types["std_msgs/msg/Header"](stamp=ts.types["builtin_interfaces/msg/Time"](
            sec=0, nanosec=1), frame_id=""), name=list(rb.name),
        position=np.asarray(rb.position), velocity=np.zeros(0), effort=np.zeros(0)),
        "sensor_msgs/msg/JointState"))
    dec2 = JointStateBatchDecoder(names, "position", None)
    s2, v2, ok2 = dec2.decode([data] * 3)
    assert ok2.all() and dec2.n_fallback == 0
    np.testing.assert_array_equal(v2[0], expect[1])


# ------------------------------------------------- per-sample serialized fast path

def _bits(a):
    return np.asarray(a, dtype=np.float64).view(np.uint64)


def test_sample_writer_bytes_decode_as_the_messages_they_stand_for():
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock
    from quad_msgs_tools.conventions import euler_channels
    from quad_msgs_tools.messages import SampleWriter
    v = np.array([1.5, -2e-9, np.nan, np.inf, 0.0, -0.0])
    for field in ("position", "effort"):
        raw = SampleWriter.jointstate(OSEM_NAMES, field).encode(123_456_789_012, v)
        m = deserialize_message(raw, JointState)
        assert list(m.name) == list(OSEM_NAMES) and m.header.frame_id == ""
        assert stamp_to_ns(m.header.stamp) == 123_456_789_012
        np.testing.assert_array_equal(_bits(getattr(m, field)), _bits(v))
        assert [len(getattr(m, f)) for f in ("position", "velocity", "effort")] == \
            [6 if f == field else 0 for f in ("position", "velocity", "effort")]
    names = euler_channels()
    w = SampleWriter.jointstate(names)
    for k in (0, 7):                          # refilled, not appended to
        t = np.arange(24.0) * (k + 1)
        m = deserialize_message(w.encode(k, t), JointState)
        assert list(m.name) == list(names)
        np.testing.assert_array_equal(m.position, t)
    e = np.array([1.0, -2.0, 3e-5, 4.0, 5.0, np.pi])
    mw = deserialize_message(SampleWriter.wrench().encode(2_000_000_003, e), WrenchStamped)
    np.testing.assert_array_equal(wrench_to_array(mw), e)
    assert stamp_to_ns(mw.header.stamp) == 2_000_000_003
    mc = deserialize_message(SampleWriter.clock().encode(5_000_000_007), Clock)
    assert stamp_to_ns(mc.clock) == 5_000_000_007
    # the same bytes every time for the same sample (padding zeroed): deterministic bags
    assert SampleWriter.wrench().encode(1, e) == SampleWriter.wrench().encode(1, e)


def test_sample_writer_refuses_what_a_stamp_or_layout_cannot_hold():
    from quad_msgs_tools.messages import SampleWriter
    w = SampleWriter.jointstate(OSEM_NAMES)
    with pytest.raises(MessageError, match="negative"):
        w.encode(-1, np.zeros(6))
    with pytest.raises(MessageError, match="overflows"):
        w.encode(2**31 * 1_000_000_000, np.zeros(6))
    with pytest.raises(MessageError, match="shape"):
        w.encode(0, np.zeros(5))


def test_jointstate_reader_equals_the_message_object_path():
    from quad_msgs_tools.messages import JointStateReader, SampleWriter
    v = np.array([1.5, -2e-9, np.nan, -np.inf, 0.0, -0.0])
    r = JointStateReader(OSEM_NAMES, "effort")
    # the suite's own bytes and rclpy's serialization of a message object: fixed offsets
    for raw in (SampleWriter.jointstate(OSEM_NAMES, "effort").encode(42, v),
                bytes(serialize_message(array_to_jointstate(v, OSEM_NAMES, "effort",
                                                            stamp_ns=42)))):
        ns, y, problem = r.decode(raw)
        assert (ns, problem) == (42, None)
        np.testing.assert_array_equal(_bits(y), _bits(v))
    assert r.n_fallback == 0
    # another order: decoded by name, same values
    order = [5, 0, 4, 1, 3, 2]
    shuffled = _js([OSEM_NAMES[i] for i in order], effort=v[order])
    shuffled.header.stamp.sec = 3
    ns, y, problem = r.decode(bytes(serialize_message(shuffled)))
    assert (ns, problem) == (3_000_000_000, None)
    np.testing.assert_array_equal(_bits(y), _bits(v))
    assert r.n_fallback == 1
    # wrong field, missing or unknown names: the stamp, no values, the reason
    for msg, match in ((_js(OSEM_NAMES, position=v), "effort has 0 values"),
                       (_js(OSEM_NAMES[:5], effort=v[:5]), "lacks channel"),
                       (_js([*OSEM_NAMES[:5], "XX"], effort=v), "lacks channel")):
        ns, y, problem = r.decode(bytes(serialize_message(msg)))
        assert ns == 0 and y is None and match in problem
    # not a JointState at all
    ns, y, problem = r.decode(b"\x00\x01\x00\x00\x07")
    assert ns is None and y is None and "not a serialized JointState" in problem


def test_all_finite_matches_isfinite():
    """One dot product in the common case, the element check otherwise: same answers,
    huge values whose square overflows included."""
    from quad_msgs_tools.messages import all_finite
    cases = [np.zeros(6), np.arange(6.0), np.full(6, 1e200), np.full(24, -1e300),
             np.array([0.0, np.nan, 0, 0, 0, 0]), np.array([np.inf] + [0.0] * 5),
             np.array([1e200, -np.inf, 0, 0, 0, 0]), np.array([np.nan]), np.zeros(0)]
    # the squares of the huge cases overflow on purpose: numpy would warn about it
    with np.errstate(over="ignore"):
        for v in cases:
            assert all_finite(v) is bool(np.isfinite(v).all()), v


def test_domain_ids_are_unique_across_processes():
    """unique_domain_id claims its id with a machine-wide lock: another process gets a
    different id; in one process an offset keeps its id, other offsets get others."""
    import subprocess
    import sys
    from quad_msgs_tools.ros_testing import unique_domain_id
    assert unique_domain_id(7) == unique_domain_id(7)
    mine = {unique_domain_id(), unique_domain_id(7)}
    assert len(mine) == 2 and all(10 <= d <= 209 for d in mine)
    code = ("from quad_msgs_tools.ros_testing import unique_domain_id as u; "
            "print(u(), u(7), u(8))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, env={k: v for k, v in __import__("os").environ.items()
                                          if k != "ROS_TEST_DOMAIN_ID"})
    theirs = {int(x) for x in out.stdout.split()}
    assert len(theirs) == 3 and not theirs & mine, (mine, theirs, out.stderr)


@pytest.mark.parametrize("frame", ["quad/M0", "h1/etmx/M0", "M0"])
def test_jointstate_reader_takes_the_fast_path_for_its_frame_and_any_frame_slowly(frame):
    from quad_msgs_tools.messages import JointStateReader, SampleWriter
    v = np.arange(6.0) * 1e-6
    raw = SampleWriter.jointstate(OSEM_NAMES, "position", frame_id=frame).encode(7, v)
    fast = JointStateReader(OSEM_NAMES, "position", frame_id=frame)
    slow = JointStateReader(OSEM_NAMES, "position")
    for r in (fast, slow):
        ns, y, problem = r.decode(raw)
        assert (ns, problem) == (7, None)
        np.testing.assert_array_equal(y, v)
    assert (fast.n_fallback, slow.n_fallback) == (0, 1)
