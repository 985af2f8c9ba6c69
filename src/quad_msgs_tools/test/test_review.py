"""quad-review on synthetic bags with known content: numbers, bad bags, CLI, HTML."""

import copy
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from quad_msgs_tools.html_check import find_chromium, render_image_check

from quad_msgs_tools.bag import BagWriter
from quad_msgs_tools.review import (ReviewConfigError, load_review_config, review_bag,
                                   summary_text, write_report)
from quad_msgs_tools.review.cli import main as cli_main
from quad_msgs_tools.review.signal_tools import settling_times
from quad_msgs_tools.synth import synth_run

TAU, F_MODE = 6.0, 0.45
KICKS = ((10.0, "L", 1e-6), (70.0, "Y", 2e-7))
STATES = ((0.0, "SAFE"), (1.0, "DAMPING"), (40.0, "DAMPED"))


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    p = tmp_path_factory.mktemp("rv") / "run"
    info = synth_run(p, duration_s=110.0, kicks=KICKS, tau_s=TAU, mode_hz=F_MODE,
                     states=STATES, law_switches=((30.0, "velocity", "modal"),),
                     gain_changes=((35.0, "damping", "low_noise"),),
                     watchdogs=((50.0, "osem_timeout"),), trips=((100.0, "osem_range"),),
                     missed_every=1000, latency_s=4e-4, bad_event_at=55.0)
    res, rv = review_bag(p)
    return p, info, res, rv


def test_events_states_and_switches_at_commanded_times(run):
    _p, _info, res, _rv = run
    assert [(k["t"], k["dof"]) for k in res["kicks"]] == [(10.0, "L"), (70.0, "Y")]
    assert [(s["t"], s["state"]) for s in res["states"]] == list(STATES)
    assert res["states"][-1]["t_end"] == pytest.approx(110.0, abs=0.01)
    assert [(e["t"], e["from"], e["to"]) for e in res["law_switches"]] == [(30.0, "velocity", "modal")]
    assert res["gain_changes"][0]["t"] == 35.0 and res["gain_changes"][0]["to"] == "low_noise"
    # the same changes seen on /parameter_events, placed with the recorder clock offset removed
    assert len(res["parameter_changes"]) == 2           # law and gain_state, no repeats
    pc = {p["name"]: p for p in res["parameter_changes"]}
    assert pc["law"]["value"] == "modal" and pc["law"]["t"] == pytest.approx(30.0, abs=1e-3)
    assert [w["reason"] for w in res["watchdog"]] == ["osem_timeout"]
    assert [t["t"] for t in res["trips"]] == [100.0]
    assert any("not JSON" in p for p in res["problems"])       # the malformed event


def test_settling_agrees_with_offline_computation(run):
    _p, info, res, _rv = run
    cfg = load_review_config()
    fr = cfg["settling"]["fractions"]
    assert [s["event"] for s in res["settling"]] == ["kick", "kick", "trip"]
    for s, (tk, dof, a), t_next in zip(res["settling"], KICKS, (70.0, 100.0)):
        assert s["primary"] == f"L3.{dof}"
        ch = s["channels"][s["primary"]]
        # offline: the noise-free response over the same window
        t = np.arange(tk - 2, t_next, 1 / 512)
        y = info["response"](t)[:, "LTVRPY".index(dof)]
        ref = settling_times(t, y, tk, fractions=fr)
        assert ch["t_2pct"] == pytest.approx(ref["fractions"][fr[0]]["t"], rel=0.02)
        assert ch["t_1e"] == pytest.approx(ref["fractions"][fr[1]]["t"], rel=0.02)
        assert ch["t_2pct_settled"] and ch["t_1e_settled"] and not ch["noise_limited"]
        # and the closed form of the envelope: 2 % within half a period below tau ln(1/0.02/peak_env)
        bound = TAU * math.log(1 / (0.02 * ch["peak"] / a))
        assert bound - 1 / (2 * F_MODE) - 0.01 <= ch["t_2pct"] <= bound + 0.01
        # the envelope's crossing is the closed form itself (design-study definition)
        assert ch["t_2pct_envelope"] == pytest.approx(bound, rel=0.01)
        assert ch["t_2pct_envelope_settled"]
        assert ch["peak"] == pytest.approx(ref["peak"], rel=0.01)


def test_rms_asd_latency_missed(run):
    _p, _info, res, _rv = run
    for key in ("duration_s", "topics", "events", "settling", "rms", "asd_at_10hz", "states"):
        assert key in res
    assert res["duration_s"] == pytest.approx(110.0, abs=0.01)
    assert res["sample_rate_hz"] == pytest.approx(512.0)
    # SAFE lasts 1 s before any kick: only white noise of rms 1e-12 on the test mass
    safe = res["rms"]["SAFE"]["testmass"]
    assert safe["n"] == 512
    assert safe["L3.L"]["rms"] == pytest.approx(1e-12, rel=0.15)
    # in DAMPED (40..110 s) the test mass carries the kick at 70 s
    assert res["rms"]["DAMPED"]["testmass"]["L3.Y"]["rms"] > 10 * safe["L3.Y"]["rms"]
    a = res["asd_at_10hz"]["all"]["testmass"]
    assert a["f_hz"] == pytest.approx(10.0, abs=0.07)
    # every stretch of this run is inside a transient's exclusion window (two kicks, a law
    # switch, a gain change, a watchdog and a trip in 110 s): no noise-only test-mass
    # spectrum, and the review says so instead of giving a number
    assert a["method"] == "hdr" and a["n_segments"] == 0 and "noise-only" in a["note"]
    assert "L3.L" not in a
    lat = res["latency"]
    assert lat["n"] == 512 * 110 and lat["n_drive_unmatched"] == 0 and lat["n_osem_unanswered"] == 0
    assert lat["p50"] == pytest.approx(4e-4, rel=0.05) and lat["max"] == pytest.approx(4e-4, rel=1e-6)
    m = res["missed_cycles"]["sim"]
    assert (m["cycles"], m["missed_cycles"]) == (512 * 110, 56)
    txt = summary_text(res)
    assert "law_switch" in txt and "2 % in" in txt and "missed cycles (sim): 56" in txt


def test_noise_only_stretch_of_white_noise(tmp_path):
    """A run without transients after its first state: the test-mass ASD at 10 Hz is the
    white noise's, with its floor and the Table I limits."""
    p = tmp_path / "quiet"
    synth_run(p, duration_s=60.0, kicks=(), states=((0.0, "DAMPING"),), law_switches=(),
              gain_changes=())
    res, _ = review_bag(p)
    a = res["asd_at_10hz"]["all"]["testmass"]
    # noise-only from 20 s (the state change at 0 s is a transient) to 60 s: 16 s segments
    assert a["segment_s"] == 16.0 and a["n_segments"] == 3
    assert a["band_hz"] == pytest.approx([9.9, 10.1])
    assert a["L3.L_limit"] == pytest.approx(1e-20) and "L3.R_limit" not in a
    # white noise of rms s sampled at fs: one-sided ASD sqrt(2/fs) s; 0.2 Hz x 16 s = 3
    # bins x 3 segments: the band mean's std ~ 25 % in PSD, 3 sigma 38 % in ASD
    for n in ("L3.L", "L3.T", "L3.Y"):
        assert a[n] == pytest.approx(1e-12 * math.sqrt(2 / 512), rel=0.4)
        assert not a[n + "_below_floor"] and a[n + "_floor"] < 1e-2 * a[n]
    assert a["L3.L_ratio"] == pytest.approx(a["L3.L"] / 1e-20)
    assert [(r["state"], r["law"]) for r in res["noise_spectra"]] == [("DAMPING", "unknown")]
    txt = summary_text(res)
    assert "of the noise-only stretches (3 segments of 16 s" in txt and "(floor " in txt


def test_json_cli_is_strict_and_documented_keys(run, capsys):
    p = run[0]
    assert cli_main([str(p), "--json", "--progress", "off"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["schema"] == "quad-review/1"
    assert out["kicks"][0]["t"] == 10.0
    doc = (Path(__file__).resolve().parents[3] / "docs" / "review.md").read_text()
    for key in out:
        assert f"`{key}`" in doc, f"--json key {key!r} is not documented in docs/review.md"


def test_sqlite3_bag_gives_same_numbers(run, tmp_path):
    p = tmp_path / "sq"
    synth_run(p, duration_s=30.0, storage="sqlite3", kicks=((5.0, "L", 1e-6),), tau_s=2.0,
              states=STATES[:2], law_switches=(), gain_changes=())
    q = tmp_path / "mc"
    synth_run(q, duration_s=30.0, storage="mcap", kicks=((5.0, "L", 1e-6),), tau_s=2.0,
              states=STATES[:2], law_switches=(), gain_changes=())
    a, _ = review_bag(p)
    b, _ = review_bag(q)
    assert a["bag"]["storage"] == "sqlite3" and b["bag"]["storage"] == "mcap"
    assert a["settling"] == b["settling"]
    # same samples, batched differently: equal up to summation order
    assert _flat(a["rms"]) == pytest.approx(_flat(b["rms"]), rel=1e-9)
    assert _flat(a["asd_at_10hz"]) == pytest.approx(_flat(b["asd_at_10hz"]), rel=1e-9)


def _flat(d, prefix=""):
    """The numbers of a nested dict (strings, lists and None left out)."""
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}/"))
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            out[prefix + k] = v
    return out


def test_missing_topics_reviews_the_rest(tmp_path):
    p = tmp_path / "notruth"
    synth_run(p, duration_s=20.0, roles=("osem", "drive", "events", "state"),
              kicks=((5.0, "L", 1e-6),), states=STATES[:2], law_switches=(), gain_changes=())
    res, _ = review_bag(p)
    miss = [x for x in res["problems"] if x.startswith("missing topics")]
    assert miss and "/quad/truth" in miss[0] and "/diagnostics" in miss[0]
    assert res["kicks"][0]["t"] == 5.0
    assert res["settling"][0]["note"] == "no test-mass samples after this event"
    assert res["latency"]["n"] == 20 * 512
    assert "testmass" not in res["rms"]["all"]


def test_empty_bag(tmp_path, capsys):
    p = tmp_path / "empty"
    with BagWriter(p) as w:
        w.add_topic("/quad/osem", "sensor_msgs/msg/JointState")
    res, rv = review_bag(p)
    assert res["problems"][0] == "the bag holds no messages"
    assert res["duration_s"] == 0.0 and res["settling"] == [] and res["states"] == []
    write_report(res, rv, tmp_path / "rep")                     # still renders
    assert (tmp_path / "rep" / "index.html").is_file()
    assert cli_main([str(p), "--progress", "off"]) == 0
    assert "the bag holds no messages" in capsys.readouterr().out


def test_not_a_bag(tmp_path, capsys):
    f = tmp_path / "x.txt"
    f.write_text("not a bag")
    assert cli_main([str(f)]) == 2
    assert "not a rosbag2" in capsys.readouterr().err
    assert cli_main([str(tmp_path / "nope")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_truncated_bag_reviews_what_is_readable(tmp_path):
    p = tmp_path / "cut"
    info = synth_run(p, duration_s=60.0, kicks=((10.0, "L", 1e-6),), tau_s=3.0,
                     states=STATES[:2], law_switches=((25.0, "velocity", "modal"),),
                     gain_changes=(), stop_after_s=40.0, flush_period_s=0.2)
    w = info["writer"]
    w.flush()
    w._w.storage.bio.close()          # the process "dies": no summary, footer or metadata
    f = p / "cut.mcap"
    data = f.read_bytes()
    f.write_bytes(data[:len(data) - 5000])                       # and the last write was torn
    res, _ = review_bag(p)
    assert res["bag"]["mode"] == "stream" and res["bag"]["truncated"]
    assert any("metadata.yaml is missing" in x for x in res["problems"])
    assert any("ends inside a record" in x for x in res["problems"])
    assert res["kicks"][0]["t"] == 10.0 and res["law_switches"][0]["t"] == 25.0
    assert 35.0 < res["duration_s"] < 40.0
    s = res["settling"][0]["channels"]["L3.L"]
    assert s["t_2pct_settled"] and s["t_2pct"] == pytest.approx(
        3.0 * math.log(1 / (0.02 * s["peak"] / 1e-6)), abs=1.2)


def test_bad_config_is_a_clear_error(tmp_path, capsys):
    bad = tmp_path / "r.yaml"
    bad.write_text("review: {requirements: {reference_hz: -1}}\n")
    with pytest.raises(ReviewConfigError, match="reference_hz must be a number > 0"):
        load_review_config(bad)
    bad.write_text("review: {requirements: {reference_hz: 10}}\n")
    with pytest.raises(ReviewConfigError, match="incomplete or malformed"):
        load_review_config(bad)
    assert cli_main([str(tmp_path), "--config", str(bad)]) == 2
    assert "incomplete or malformed" in capsys.readouterr().err
    with pytest.raises(ReviewConfigError, match="cannot read"):
        load_review_config(tmp_path / "missing.yaml")


@pytest.mark.slow
@pytest.mark.skipif(find_chromium() is None, reason="needs Debian's chromium (apt-get install chromium)")
def test_html_report_renders_in_headless_chromium(run, tmp_path):
    _p, _info, res, rv = run
    rv.cfg = copy.deepcopy(rv.cfg)
    rv.cfg["plots"]["max_event_plots"] = 4
    page = write_report(res, rv, tmp_path / "report")
    text = page.read_text()
    assert "src=\"data:image/png;base64," in text and "src=\"http" not in text
    n_img = text.count("<img ")
    assert n_img >= 7
    check, log = render_image_check(text, tmp_path)
    assert check["errors"] == []
    assert len(check["widths"]) == n_img and all(w > 0 for w in check["widths"])
    assert "Uncaught" not in log and ":CONSOLE(" not in log


def test_progress_bar_only_when_asked_or_on_a_tty(run, capsys):
    p = run[0]
    assert cli_main([str(p)]) == 0                      # auto: stderr is not a TTY here
    assert capsys.readouterr().err == ""
    assert cli_main([str(p), "--progress", "on"]) == 0
    err = capsys.readouterr().err
    assert "review" in err and "msg" in err


def test_state_events_are_authoritative_over_the_latched_topic():
    from quad_msgs_tools.bag import TopicInfo
    from quad_msgs_tools.review import Reviewer
    rv = Reviewer({"/quad/osem": TopicInfo("sensor_msgs/msg/JointState", 0)})
    rv.first_log = 0
    rv._state_change(0.5, "SAFE", "supervisor/state")          # before any event: used
    rv._event({"type": "state", "t": 2.0, "from": "SAFE", "to": "DAMPING"}, 2.0)
    # a late recorder gets the latched history at its join time: ignored now
    rv._sparse_one(4_900_000_000, "state", _string_cdr("SAFE"))
    rv._sparse_one(4_900_000_001, "state", _string_cdr("DAMPING"))
    rv._event({"type": "state", "t": 20.0, "from": "DAMPING", "to": "DAMPED"}, 20.0)
    assert [(t, s) for t, s, _src in rv.states] == [(0.0, "SAFE"), (2.0, "DAMPING"), (20.0, "DAMPED")]
    np.testing.assert_array_equal(rv._state_index(np.array([-1.0, 1.0, 2.0, 25.0])), [-1, 0, 1, 2])
    assert rv.n_state_msgs == 2


def _string_cdr(text):
    from quad_msgs_tools.bag import typestore
    ts = typestore()
    return bytes(ts.serialize_cdr(ts.types["std_msgs/msg/String"](data=text), "std_msgs/msg/String"))


def test_noise_limited_settling_is_flagged(tmp_path):
    p = tmp_path / "noisy"
    # kick peak ~1e-8 against 1e-9 rms motion: 2 % of the peak is far below the noise
    synth_run(p, duration_s=40.0, kicks=((5.0, "L", 1e-8),), noise=1e-9, states=STATES[:2],
              law_switches=(), gain_changes=())
    res, _ = review_bag(p)
    ch = res["settling"][0]["channels"]["L3.L"]
    assert ch["noise_limited"] and ch["noise_rms"] == pytest.approx(1e-9, rel=0.3)
    assert "NOISE-LIMITED" in summary_text(res)


def test_parameter_sets_to_the_same_value_are_not_changes():
    from quad_msgs_tools.bag import TopicInfo
    from quad_msgs_tools.review import Reviewer
    from quad_msgs_tools.synth import _param_event
    rv = Reviewer({"/parameter_events": TopicInfo("rcl_interfaces/msg/ParameterEvent", 4)})
    # logged 0.25 s after the change: the event's own stamp is the time of the change
    for i, v in enumerate(["velocity", "velocity", "modal", "modal"]):
        rv.feed("/parameter_events", (i + 1) * 1_000_000_000 + 250_000_000,
                _param_event((i + 1) * 1_000_000_000, "/quad/damping", "control_law", v))
    res = rv.finish()
    assert [(p["t"], p["value"]) for p in res["parameter_changes"]] == [(1.0, "velocity"), (3.0, "modal")]
    assert res["n_parameter_sets_unchanged"] == 2


def test_review_core_is_pure(run):
    """Reviewing a bag of DDS-serialized messages imports no rclpy (pure core)."""
    code = ("import sys; from quad_msgs_tools.review import review_bag; "
            f"res, rv = review_bag({str(run[0])!r}); "
            "assert res['kicks'], res['problems']; "
            "bad = [m for m in sys.modules if m == 'rclpy' or m.startswith('rclpy.')]; "
            "assert not bad, bad")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]


def test_decimated_truth_uses_its_own_rate(tmp_path):
    p = tmp_path / "dec"
    synth_run(p, duration_s=90.0, kicks=((35.0, "L", 1e-6),), tau_s=TAU, mode_hz=F_MODE,
              states=((0.0, "SAFE"), (30.0, "DAMPING")), law_switches=(), gain_changes=(),
              truth_decimation=4)
    cfg = copy.deepcopy(load_review_config())
    cfg["noise_spectrum"]["exclude"]["switch_s"] = 0.0   # SAFE's noise: 0 .. 28 s
    res, _ = review_bag(p, config=cfg)
    assert res["sample_rates_hz"] == {"osem": 512.0, "truth": 128.0, "drive": 512.0}
    a = res["asd_at_10hz"]["SAFE"]["testmass"]          # 28 s of white noise only
    # 8 s segments (1024 samples at 128 Hz, + 6 for the differences), 50 % overlap
    assert a["f_hz"] == pytest.approx(10.0, abs=0.07) and a["n_segments"] == 5
    assert a["segment_s"] == 8.0
    # white noise at 128 Hz; 1 Hz band (2 % x 10 Hz... the nearest 9 bins) x 5 segments
    assert a["L3.T"] == pytest.approx(1e-12 * math.sqrt(2 / 128), rel=0.3)
    ch = res["settling"][0]["channels"]["L3.L"]
    assert ch["t_2pct_envelope"] == pytest.approx(TAU * math.log(1 / (0.02 * ch["peak"] / 1e-6)), rel=0.02)


def test_a_layouts_own_channel_names_are_reviewed_under_them(tmp_path):
    # a small triple's topics carry T1 T2 T3 LF RT SD: the same numbers under its names
    kw = dict(duration_s=20.0, kicks=((5.0, "L", 1e-6),), tau_s=2.0, states=STATES[:2],
              law_switches=(), gain_changes=())
    triple = ["T1", "T2", "T3", "LF", "RT", "SD"]
    synth_run(tmp_path / "quad", **kw)
    synth_run(tmp_path / "triple", osem_names=triple, **kw)
    a, _ = review_bag(tmp_path / "quad")
    b, _ = review_bag(tmp_path / "triple")
    assert not b["nonfinite_samples"] and b["problems"] == a["problems"]
    for sig in ("osem", "drive"):
        got = b["rms"]["all"][sig]
        assert [n for n in triple if n in got] == triple and "F1" not in got
        # the same samples: equal up to summation order (the batches may differ)
        for mine, quads in (("T1", "F1"), ("SD", "SD")):
            assert got[mine] == pytest.approx(a["rms"]["all"][sig][quads], rel=1e-9)
    assert [x["primary"] for x in a["settling"]] == [x["primary"] for x in b["settling"]]
    for x, y in zip(a["settling"], b["settling"]):
        assert _flat(x) == pytest.approx(_flat(y), rel=1e-9)
    assert _flat(a["latency"]) == pytest.approx(_flat(b["latency"]), rel=1e-9)


def test_drives_repeating_an_answered_stamp_are_counted_not_matched(tmp_path):
    """The damping node's stale ramp after a lockstep clock stopped is stamped on the last
    osem's stamp: each such drive is a repeat, not an answer, and is counted as one; two
    answers out of stamp order are still answers."""
    from quad_msgs_tools.conventions import OSEM_NAMES
    from quad_msgs_tools.messages import JointStateBatchEncoder
    fs, n, extra = 256.0, 512, 4
    stamps = np.round(np.arange(n) * 1e9 / fs).astype(np.int64)
    y = np.zeros((n, 6))
    enc_o = JointStateBatchEncoder(OSEM_NAMES, "position")
    enc_d = JointStateBatchEncoder(OSEM_NAMES, "effort")
    p = tmp_path / "bag"
    with BagWriter(p) as w:
        w.add_topic("/quad/osem", "sensor_msgs/msg/JointState")
        w.add_topic("/quad/drive", "sensor_msgs/msg/JointState")
        ro_all, rd_all = enc_o.encode(stamps, y), enc_d.encode(stamps, y)
        order = list(range(n))
        order[10], order[11] = 11, 10     # two answers out of stamp order (log-time ties)
        for k in range(n):
            w.write("/quad/osem", int(stamps[k]) + 1000, ro_all[k])
            w.write("/quad/drive", int(stamps[k]) + 2000, rd_all[order[k]])
        last = np.full(extra, stamps[-1])
        for j, rd in enumerate(enc_d.encode(last, np.zeros((extra, 6)))):
            w.write("/quad/drive", int(stamps[-1]) + 10**8 * (j + 1), rd)
    res, _rv = review_bag(p)
    lat = res["latency"]
    assert res["topics"]["/quad/drive"]["count"] == n + extra
    assert (lat["n_drive_matched"], lat["n_drive_repeated"], lat["n_drive_unmatched"],
            lat["n_osem_unanswered"]) == (n, extra, 0, 0)
    assert lat["n"] == n            # the latency of first answers only
    assert f"drives repeating an answered osem stamp: {extra}" in summary_text(res)
