"""Unit tests of the pure supervisor state machine (no ROS)."""

import json
import math

import numpy as np
import pytest

from quad_damping.supervisor import STATES, Supervisor, SupervisorConfig

FS = 256.0


def feed(sup, t, Y, U=None, block=64):
    changes = []
    for i in range(0, len(t), block):
        sl = slice(i, i + block)
        if U is not None:
            changes += sup.update_drive(t[sl], U[sl])
        changes += sup.update_osem(t[sl], Y[sl])
    return changes


def times(t0, t1):
    n = int(round((t1 - t0) * FS))
    return t0 + np.arange(n) / FS


def cfg(**kw):
    base = dict(fs=FS, band_hz=(0.1, 10.0), rms_time_s=1.0, settle_rms_m=1e-6,
                settle_hold_s=2.0, trip_rms_m=1e-4, trip_holdoff_s=3.0, engage_after_s=1.0,
                output_limit_n=1.0)
    base.update(kw)
    return SupervisorConfig(**base)


def test_blrms_of_in_band_sine_is_amplitude_over_sqrt2_and_out_of_band_is_rejected():
    sup = Supervisor(cfg(rms_time_s=2.0))
    t = times(0, 40)
    a = 3e-6
    Y = np.zeros((t.size, 6))
    Y[:, 0] = a * np.sin(2 * np.pi * 1.0 * t)          # in band
    Y[:, 1] = a * np.sin(2 * np.pi * 60.0 * t)         # far above the 10 Hz edge
    feed(sup, t, Y)
    rms = sup.blrms
    assert rms[0] == pytest.approx(a / math.sqrt(2), rel=0.03)
    # 2nd-order Butterworth edge: |H(60 Hz)| ~ (10/60)^2 = 0.028
    assert rms[1] < 0.05 * a / math.sqrt(2)
    assert np.all(rms[2:] == 0)


def test_engage_then_settle_after_decaying_kick_with_predicted_settling_time():
    c = cfg()
    sup = Supervisor(c)
    assert sup.state == "SAFE"
    t = times(0, 60)
    A, tau, t_kick = 1e-5, 3.0, 5.0
    Y = np.zeros((t.size, 6))
    after = t >= t_kick
    Y[after, 2] = A * np.exp(-(t[after] - t_kick) / tau) * np.sin(2 * np.pi * 0.8 * (t[after] - t_kick))
    sup.note_event({"type": "kick", "t": t_kick, "dof": "V", "size": 1.0, "kind": "impulse"})
    changes = feed(sup, t, Y)
    states = [(tr.from_state, tr.to_state) for tr in changes]
    assert states[0] == ("SAFE", "DAMPING")
    assert changes[0].t == pytest.approx(c.engage_after_s, abs=64 / FS)
    assert ("DAMPING", "DAMPED") in states
    m = sup.metrics()
    (d,) = m["disturbances"]
    # envelope rms A e^{-t/tau}/sqrt(2) crosses 1e-6 at tau ln(A / (sqrt2 1e-6)) = 5.98 s;
    # the mean-square average lags by about rms_time_s / 2.
    t_pred = tau * math.log(A / (math.sqrt(2) * c.settle_rms_m))
    assert t_pred <= d["settle_time_s"] <= t_pred + 2 * c.rms_time_s
    json.dumps(m)  # serialisable
    total = sum(m["time_in_state_s"].values())
    assert total == pytest.approx(t[-1] - t[0], abs=1e-9)
    assert m["n_trips"] == 0


def test_results_do_not_depend_on_block_size():
    rng = np.random.default_rng(1)
    t = times(0, 30)
    Y = 2e-6 * rng.standard_normal((t.size, 6))
    U = 0.6 * rng.standard_normal((t.size, 6))
    out = []
    for block in (1, 7, 256):
        sup = Supervisor(cfg())
        feed(sup, t[:2000], Y[:2000], U[:2000], block=block)
        out.append((sup.blrms.copy(), sup.saturation_fraction, sup.watchdog_blrms.copy()))
    # (state changes are decided at block ends, so only the averages are compared)
    for blrms, sat, wd in out[1:]:
        np.testing.assert_allclose(blrms, out[0][0], rtol=1e-10)
        np.testing.assert_allclose(wd, out[0][2], rtol=1e-10)
        assert sat == pytest.approx(out[0][1], rel=1e-10)


def test_trip_on_blrms_then_recover_after_holdoff():
    c = cfg()
    sup = Supervisor(c)
    t = times(0, 40)
    Y = np.zeros((t.size, 6))
    fault = (t >= 10) & (t < 15)
    Y[fault, 4] = 1e-3 * np.sin(2 * np.pi * 2.0 * t[fault])    # an injected sensor fault
    changes = feed(sup, t, Y)
    seq = [tr.to_state for tr in changes]
    assert seq[:2] == ["DAMPING", "DAMPED"]
    assert "TRIPPED" in seq
    i = seq.index("TRIPPED")
    assert seq[i + 1] == "DAMPING"
    trip_t, back_t = changes[i].t, changes[i + 1].t
    assert 10 <= trip_t < 10.5
    assert changes[i].reason == "osem_blrms"
    # clears only after the fault stops and the average decays, then waits the hold-off
    assert back_t >= 15 + c.trip_holdoff_s
    m = sup.metrics()
    assert m["n_trips"] == 1 and m["trips"][0]["channel"] == "RT"
    assert seq[-1] == "DAMPED"


def test_trip_on_drive_saturation():
    sup = Supervisor(cfg(trip_saturation_fraction=0.3, watchdog_time_s=1.0))
    t = times(0, 20)
    Y = np.zeros((t.size, 6))
    U = np.zeros((t.size, 6))
    U[t >= 8, 0] = 1.0                 # stuck at the output limit
    changes = feed(sup, t, Y, U)
    trips = [tr for tr in changes if tr.to_state == "TRIPPED"]
    assert trips and trips[0].reason == "drive_saturation"
    # fraction average with watchdog_time_s = 1 s crosses 0.3 at -ln(0.7) = 0.36 s after onset
    assert 8.3 <= trips[0].t <= 8.7


def test_saturation_grace_holds_off_only_the_saturation_trip_after_engaging():
    """A drive saturated from the start: without a grace the watchdog trips as soon as
    damping engages (t = 1 s); with 6 s it trips at the end of the grace. A BLRMS fault
    inside the grace still trips at once."""
    t = times(0, 20)
    Y = np.zeros((t.size, 6))
    U = np.full((t.size, 6), 1.0)          # at the output limit throughout
    kw = dict(trip_saturation_fraction=0.3, watchdog_time_s=1.0)
    # (the state machine runs once per 0.25 s block: engage and trip are a block apart)
    changes = feed(Supervisor(cfg(**kw)), t, Y, U)
    assert changes[0].to_state == "DAMPING" and 1.0 <= changes[0].t <= 1.3
    assert changes[1].to_state == "TRIPPED" and changes[1].reason == "drive_saturation"
    assert changes[1].t <= changes[0].t + 0.3
    changes = feed(Supervisor(cfg(saturation_grace_s=6.0, **kw)), t, Y, U)
    assert changes[0].to_state == "DAMPING" and 1.0 <= changes[0].t <= 1.3
    trips = [tr for tr in changes if tr.to_state == "TRIPPED"]
    assert trips[0].reason == "drive_saturation"
    assert changes[0].t + 6.0 <= trips[0].t <= changes[0].t + 6.3
    # the BLRMS half is not held off: a 1e-3 m fault at 3 s trips within the grace
    Yf = Y.copy()
    on = t >= 3.0
    Yf[on, 2] = 1e-3 * np.sin(2 * np.pi * 3.0 * t[on])
    trips = [tr for tr in feed(Supervisor(cfg(saturation_grace_s=6.0, **kw)), t, Yf, U)
             if tr.to_state == "TRIPPED"]
    assert trips[0].reason == "osem_blrms" and 3.0 <= trips[0].t <= 3.5


def test_watchdog_average_is_faster_than_the_settling_average():
    # a 1e-3 m fault at 3 Hz: BLRMS 7.1e-4 m; the watchdog's mean square (tau 0.25 s)
    # crosses trip_rms_m = 1e-4 m after 0.25 ln(1 / (1 - 0.02)) = 5 ms, the settling one
    # (tau 1 s) only after 20 ms; with the band-pass delay the trip comes within 50 ms
    sup = Supervisor(cfg(watchdog_time_s=0.25))
    t = times(0, 6)
    Y = np.zeros((t.size, 6))
    on = t >= 4.0
    Y[on, 1] = 1e-3 * np.sin(2 * np.pi * 3.0 * (t[on] - 4.0) + np.pi / 2)
    changes = feed(sup, t, Y, block=1)
    trip = [tr for tr in changes if tr.to_state == "TRIPPED"][0]
    assert 4.0 < trip.t < 4.05
    assert sup.watchdog_blrms[1] > sup.blrms[1]


def test_no_auto_recover_stays_tripped():
    sup = Supervisor(cfg(auto_recover=False))
    t = times(0, 30)
    Y = np.zeros((t.size, 6))
    Y[(t > 5) & (t < 6), 0] = 1e-2
    changes = feed(sup, t, Y)
    assert changes[-1].to_state == "TRIPPED" and sup.state == "TRIPPED"


def test_requests():
    sup = Supervisor(cfg(engage_after_s=math.inf))
    t = times(0, 3)
    Y = np.zeros((t.size, 6))
    assert feed(sup, t[:256], Y[:256]) == []          # no auto engage
    sup.request("DAMPED")
    (tr,) = sup.update_osem(t[256:300], Y[256:300])
    assert (tr.from_state, tr.to_state, tr.reason) == ("SAFE", "DAMPED", "requested")
    sup.request("SAFE")
    assert sup.update_osem(t[300:310], Y[300:310])[0].to_state == "SAFE"
    with pytest.raises(ValueError, match="TRIPPED cannot be requested"):
        sup.request("TRIPPED")
    with pytest.raises(ValueError, match="unknown state"):
        sup.request("ASLEEP")
    assert sup.state == "SAFE"


def test_bad_blocks_are_rejected_and_change_nothing():
    sup = Supervisor(cfg())
    t = times(0, 1)
    Y = np.zeros((t.size, 6))
    sup.update_osem(t[:100], Y[:100])
    before = (sup.blrms.copy(), sup.state, sup.metrics()["t"])
    bad = Y[100:120].copy()
    bad[3, 2] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        sup.update_osem(t[100:120], bad)
    with pytest.raises(ValueError, match="shape"):
        sup.update_osem(t[100:120], Y[100:120, :5])
    with pytest.raises(ValueError, match="not after the last"):
        sup.update_osem(t[50:60], Y[50:60])
    with pytest.raises(ValueError, match="must increase"):
        sup.update_osem(t[120:110:-1], Y[110:120])
    after = (sup.blrms, sup.state, sup.metrics()["t"])
    np.testing.assert_array_equal(before[0], after[0])
    assert before[1:] == after[1:]


@pytest.mark.parametrize("kw, match", [
    (dict(fs=-1.0), "fs"),
    (dict(band_hz=(20.0, 5.0)), "band_hz"),
    (dict(band_hz=(1.0, 200.0)), "band_hz"),
    (dict(settle_rms_m=1e-3, trip_rms_m=1e-4), "below trip_rms_m"),
    (dict(trip_saturation_fraction=1.5), "trip_saturation_fraction"),
    (dict(settle_hold_s=float("nan")), "settle_hold_s"),
    (dict(saturation_grace_s=-1.0), "saturation_grace_s"),
    (dict(initial_state="ON"), "initial_state"),
])
def test_config_validation(kw, match):
    with pytest.raises(ValueError, match=match):
        cfg(**kw)


def test_config_from_dict_rejects_unknown_keys():
    with pytest.raises(ValueError, match="unknown supervisor settings"):
        SupervisorConfig.from_dict({"fs": 256.0, "trip_rms": 1.0})
    assert SupervisorConfig.from_dict({"fs": 512.0}).fs == 512.0


def test_events_counted_in_metrics():
    sup = Supervisor(cfg())
    sup.note_event({"type": "law_switch", "t": 1.0, "from": "simple", "to": "modal"})
    sup.note_event({"type": "gain_state", "t": 2.0, "from": "damping", "to": "low_noise"})
    sup.note_event({"type": "whatever", "t": 3.0})
    m = sup.metrics()
    assert m["n_law_switches"] == 1 and m["law_switches"][0]["to"] == "modal"
    assert m["gain_changes"][0]["to"] == "low_noise"
    assert set(m["time_in_state_s"]) == set(STATES)


def test_block_aligner_pairs_drives_with_their_samples_whatever_the_arrival_order():
    from quad_damping.supervisor import BlockAligner
    fs, block = 100.0, 4
    t = np.arange(12) / fs
    Y = np.arange(72.0).reshape(12, 6)
    U = -Y
    results = []
    rng = np.random.default_rng(3)
    for trial in range(20):
        a = BlockAligner(block, 6, max_lag=64)   # the fallback is tested below
        # the same two streams, each in order (one writer each), interleaved differently
        # on every trial; drive k comes after osem k (it answers it)
        order, ko, kd = [], 0, 0
        while kd < 12:
            if ko < 12 and (kd >= ko or rng.uniform() < 0.5):
                order.append(("o", ko))
                ko += 1
            else:
                order.append(("d", kd))
                kd += 1
        out = []
        for kind, k in order:
            (a.add_osem if kind == "o" else a.add_drive)(t[k], (Y if kind == "o" else U)[k])
            out += a.pop_ready()
        results.append(out)
    for out in results:
        assert len(out) == 3
        for j, (tb, Yb, td, Ub) in enumerate(out):
            ks = np.arange(j * block, (j + 1) * block)
            np.testing.assert_array_equal(tb, t[ks])
            np.testing.assert_array_equal(Yb, Y[ks])
            np.testing.assert_array_equal(td, t[ks])           # exactly the block's drives
            np.testing.assert_array_equal(Ub, U[ks])


def test_block_aligner_stops_waiting_for_drives_that_stopped():
    from quad_damping.supervisor import BlockAligner
    a = BlockAligner(2, 6, max_lag=6)
    a.add_drive(0.0, np.zeros(6))                    # a damping node answered twice
    a.add_drive(0.01, np.zeros(6))
    for k in range(5):
        a.add_osem(k * 0.01, np.zeros(6))
    assert [len(b[0]) for b in a.pop_ready()] == [2]   # the block its drive answered
    a.add_osem(0.05, np.zeros(6))
    a.add_osem(0.06, np.zeros(6))                      # 5 waiting: still below max_lag
    a.add_osem(0.07, np.zeros(6))                      # 6: released without drives
    got = a.pop_ready()
    assert len(got) == 1 and got[0][2].size == 0 and a.released_without_drives == 1
    b = BlockAligner(2, 6, max_lag=6)                  # no drive publisher: no waiting
    b.add_osem(0.0, np.zeros(6))
    b.add_osem(0.01, np.zeros(6))
    assert b.pop_ready() == [] and len(b.pop_ready(expect_drives=False)) == 1
    with pytest.raises(ValueError):
        BlockAligner(4, 6, max_lag=2)


def test_block_aligner_drops_duplicate_and_old_drives():
    from quad_damping.supervisor import BlockAligner
    a = BlockAligner(2, 6, max_lag=8)
    for k, t in enumerate([0.0, 0.01, 0.01, 0.005, 0.02, 0.03]):
        a.add_drive(t, np.full(6, k))
    for t in (0.0, 0.01, 0.02, 0.03):
        a.add_osem(t, np.zeros(6))
    blocks = a.pop_ready()
    assert [b[2].tolist() for b in blocks] == [[0.0, 0.01], [0.02, 0.03]]
    assert a.drives_out_of_order == 2


def test_a_silent_stream_trips_and_holds_the_trip_until_it_resumes():
    c = cfg()
    sup = Supervisor(c)
    t = times(0, 10)
    assert [tr.to_state for tr in feed(sup, t, np.zeros((t.size, 6)))][:2] == \
        ["DAMPING", "DAMPED"]
    (tr,) = sup.note_silence("drive", 2.5)
    assert (tr.to_state, tr.reason, tr.t) == ("TRIPPED", "drive_silent", t[-1])
    assert sup.metrics()["trips"][-1] == {"t": t[-1], "reason": "drive_silent",
                                          "channel": None, "value": 2.5}
    assert sup.note_silence("osem", 3.0) == []         # already tripped: one trip
    # quiet data, but the drive is still silent: no recovery, however long
    t2 = times(10, 30)
    assert feed(sup, t2, np.zeros((t2.size, 6))) == []
    sup.note_alive("drive")
    sup.note_alive("osem")
    t3 = times(30, 40)
    seq = [tr.to_state for tr in feed(sup, t3, np.zeros((t3.size, 6)))]
    assert seq[0] == "DAMPING"


def test_silence_in_safe_does_not_trip():
    sup = Supervisor(cfg(engage_after_s=math.inf))
    t = times(0, 2)
    feed(sup, t, np.zeros((t.size, 6)))
    assert sup.state == "SAFE" and sup.note_silence("osem", 5.0) == []
    assert sup.silent == {"osem"}


# ------------------------------------------------------------------ MEASURING
def _sine(t, a, f=1.0, channel=0):
    Y = np.zeros((t.size, 6))
    Y[:, channel] = a * np.sin(2 * np.pi * f * t)
    return Y


def _exc(state, t, **kw):
    return {"type": "excitation", "state": state, "t": t, "kind": "multisine",
            "dofs": ["L"], **kw}


def _to_damped(sup, t1=10):
    t = times(0, t1)
    assert [tr.to_state for tr in feed(sup, t, np.zeros((t.size, 6)))] == ["DAMPING", "DAMPED"]
    return t1


def test_an_injection_in_damped_would_redamp_but_measuring_holds_the_state():
    # the injection: a 1 Hz line of 2e-5 m (BLRMS 1.4e-5 m), above redamp_rms_m and
    # settle_rms_m, 7x below trip_rms_m
    c = cfg(redamp_rms_m=5e-6)
    plain = Supervisor(c)
    t0 = _to_damped(plain)
    t = times(t0, t0 + 20)
    assert [tr.to_state for tr in feed(plain, t, _sine(t, 2e-5))] == ["DAMPING"]

    sup = Supervisor(c)
    t0 = _to_damped(sup)
    (tr,) = sup.note_event(_exc("start", t0))
    assert (tr.from_state, tr.to_state, tr.reason) == ("DAMPED", "MEASURING", "excitation")
    assert tr.t == sup.t_last and sup.measuring_from == "DAMPED"
    assert feed(sup, t, _sine(t, 2e-5)) == []
    (tr,) = sup.note_event(_exc("end", t0 + 20))
    assert (tr.to_state, tr.reason) == ("DAMPED", "excitation end")
    # the ring-down of the injection (the 1 s mean square still holds it) does not redamp
    t2 = times(t0 + 20, t0 + 30)
    assert feed(sup, t2, np.zeros((t2.size, 6))) == []
    # once settled again (below settle_rms_m for settle_hold_s) the redamp check is back
    t3 = times(t0 + 30, t0 + 40)
    assert [tr.to_state for tr in feed(sup, t3, _sine(t3, 2e-5))] == ["DAMPING"]
    m = sup.metrics()
    assert m["measurements"] == [{"t_start": t0, "t_end": t0 + 20, "end": "end",
                                  "kind": "multisine", "dofs": ["L"], "from": "DAMPED"}]
    assert m["time_in_state_s"]["MEASURING"] == pytest.approx(20.0, abs=1 / FS)
    assert set(m["time_in_state_s"]) == set(STATES)


def test_measuring_from_damping_goes_back_to_damping_and_does_not_settle_meanwhile():
    sup = Supervisor(cfg(engage_after_s=0.5))
    t = times(0, 1)
    feed(sup, t, _sine(t, 2e-5))
    assert sup.state == "DAMPING"
    assert [tr.to_state for tr in sup.note_event(_exc("start", 1.0))] == ["MEASURING"]
    t2 = times(1, 20)
    assert feed(sup, t2, np.zeros((t2.size, 6))) == []       # quiet, yet no DAMPED
    (tr,) = sup.note_event(_exc("aborted", 20.0))
    assert (tr.to_state, tr.reason) == ("DAMPING", "excitation aborted")
    t3 = times(20, 30)
    assert [tr.to_state for tr in feed(sup, t3, np.zeros((t3.size, 6)))] == ["DAMPED"]


@pytest.mark.parametrize("fault", ["blrms", "saturation", "silence"])
def test_the_watchdog_stays_armed_in_measuring(fault):
    sup = Supervisor(cfg())
    t0 = _to_damped(sup)
    sup.note_event(_exc("start", t0))
    t = times(t0, t0 + 5)
    if fault == "blrms":
        changes = feed(sup, t, _sine(t, 1e-3))             # 7e-4 m BLRMS > 1e-4 m
    elif fault == "saturation":
        changes = feed(sup, t, np.zeros((t.size, 6)), U=np.ones((t.size, 6)))
    else:
        feed(sup, t, np.zeros((t.size, 6)))
        changes = sup.note_silence("drive", 3.0)
    reason = {"blrms": "osem_blrms", "saturation": "drive_saturation",
              "silence": "drive_silent"}[fault]
    assert [(tr.from_state, tr.to_state, tr.reason) for tr in changes] == \
        [("MEASURING", "TRIPPED", reason)]
    # the damping node's abort that follows the trip leaves TRIPPED alone
    assert sup.note_event(_exc("aborted", t[-1])) == []
    assert sup.state == "TRIPPED"


def test_excitation_events_outside_damping_and_requests_in_measuring():
    sup = Supervisor(cfg(engage_after_s=math.inf))
    assert sup.note_event(_exc("start", 0.0)) == []         # before any block, SAFE
    t = times(0, 2)
    feed(sup, t, np.zeros((t.size, 6)))
    assert sup.note_event(_exc("start", 2.0)) == [] and sup.state == "SAFE"
    assert sup.note_event(_exc("end", 3.0)) == []
    sup.request("DAMPED")
    t2 = times(2, 3)
    feed(sup, t2, np.zeros((t2.size, 6)))
    sup.note_event(_exc("start", 3.0))
    assert sup.state == "MEASURING"
    with pytest.raises(ValueError, match="unknown state"):
        sup.request("MEASURING_NOT_A_STATE")
    with pytest.raises(ValueError, match="MEASURING cannot be requested"):
        sup.request("MEASURING")
    sup.request("SAFE")                                      # the operator wins
    t3 = times(3, 4)
    assert [tr.to_state for tr in feed(sup, t3, np.zeros((t3.size, 6)))] == ["SAFE"]
    assert sup.note_event(_exc("end", 4.0)) == [] and sup.state == "SAFE"
    # the first record's end never came before the next start: 'lost'
    assert [m["end"] for m in sup.metrics()["measurements"]] == ["lost", "end", "end"]
