"""Tests of quad_damping.ident: periodic Y U^-1 estimates, Welch H1, the bag path, the CLI.

Every record is deterministic (seeded generators and simulator), so the statistical
checks below pass or fail the same way on every run; their thresholds are argued where
they are used.
"""

import json

import numpy as np
import pytest

from quad_msgs_tools.conventions import DOFS, OSEM_NAMES
from quad_damping.ident import (Frf, IdentError, estimate_frf, frf_welch, periodic_spectra,
                                sampled_plant_frf)
from quad_damping.ident.bagdata import estimate_from_bag, load_bag
from quad_damping.ident import cli

FS = 256.0
#: Share of high-coherence elements that must lie within K_SIGMA of the truth. For an
#: unbiased complex estimate with the std of its own period scatter (P >= 6 periods),
#: |dG|^2 / std^2 is F(2, 2(P-1))-distributed: P(> 16) = (1 + 16/(P-1))^-(P-1) is
#: 3e-4 for P = 6, so 95 % leaves room for the first-order propagation and the
#: transients of the undamped modes, and fails at once on a bias of a few std.
K_SIGMA, SHARE = 4.0, 0.95


# ------------------------------------------------------------------ helpers
def multisine(lines, period, n_periods, amp, seed):
    """Random-phase multisine (n, 6): input d is a sum of cosines on DFT bins lines[d]."""
    rng = np.random.default_rng(seed)
    t = np.arange(period * n_periods)
    x = np.zeros((t.size, 6))
    for d, bins in lines.items():
        ph = rng.uniform(0, 2 * np.pi, len(bins))
        x[:, d] = amp * np.cos(2 * np.pi * np.outer(t, bins) / period + ph).sum(axis=1)
    return x


def random_system(seed, nx=8, radius=0.7):
    """A stable discrete 6x6 system (A, B, C, D), poles inside |z| = radius."""
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.standard_normal((nx, nx)))
    A = q @ np.diag(rng.uniform(-radius, radius, nx)) @ q.T
    return A, rng.standard_normal((nx, 6)), rng.standard_normal((6, nx)), \
        0.3 * rng.standard_normal((6, 6))


def run_system(sys_, u):
    A, B, C, D = sys_
    x = np.zeros(A.shape[0])
    y = np.empty_like(u)
    for k in range(u.shape[0]):
        y[k] = C @ x + D @ u[k]
        x = A @ x + B @ u[k]
    return y


def system_frf(sys_, f, fs):
    A, B, C, D = sys_
    z = np.exp(2j * np.pi * np.asarray(f) / fs)
    return np.array([C @ np.linalg.solve(zk * np.eye(A.shape[0]) - A, B) + D for zk in z])


def sequential(sys_, bins, N, settle, P, seed, noise=0.0):
    """Six records, one input each on the same bins, of a known system."""
    rng = np.random.default_rng(seed + 100)
    out = []
    for d in range(6):
        u = multisine({d: bins}, N, settle + P, 1.0, seed + d)
        y = run_system(sys_, u) + noise * rng.standard_normal(u.shape)
        out.append(periodic_spectra(u, y, N, settle * N, P, {DOFS[d]: bins}, fs=FS))
    return out


@pytest.fixture(scope="module")
def quad():
    from quad_plant_sim import suspension as qsus
    return qsus.load()


def closed_loop(sus, exc_euler, seed):
    """The quad simulator with the velocity law in the loop plus an Euler excitation:
    (total Euler drive u (n, 6), Euler OSEM y (n, 6)), as the bag path converts them."""
    from quad_plant_sim.simulator import PlantSimulator
    from quad_damping.control.registry import make_controller
    geo = sus.geometry
    sim = PlantSimulator(sus.model, geo, FS, seed=seed)      # ground and sensor noise on
    law = make_controller("velocity", FS)
    f_exc = exc_euler @ np.linalg.inv(geo.euler_to_osem().T).T   # Euler -> coil forces
    n = exc_euler.shape[0]
    osem, coil = np.empty((n, 6)), np.empty((n, 6))
    for k in range(n):
        osem[k] = sim.output()[0]
        coil[k] = law.step(osem[k]) + f_exc[k]
        sim.step(coil[k])
    S = geo.sensing_matrix(np.zeros((6, 6)))
    return geo.wrench_from_coils(coil), osem @ S.T


def within(frf, G_true, coh_min=0.9):
    """Share of elements within K_SIGMA std of the truth, over rows (outputs) whose
    coherence is >= coh_min, and the number of such elements."""
    r = np.abs(frf.G - G_true) / np.maximum(frf.std, 1e-300)
    hi = np.broadcast_to((frf.coherence >= coh_min)[:, :, None], r.shape)
    return float(np.mean(r[hi] < K_SIGMA)), int(hi.sum())


# --------------------------------------------------------------- exact recovery
def test_sequential_noise_free_recovers_the_system_to_round_off():
    sys_ = random_system(1)
    N, bins = 256, np.arange(1, 128, 3)
    # 0.7^256 ~ 1e-40: one settle period leaves no transient
    frf = estimate_frf(sequential(sys_, bins, N, 1, 2, seed=5))
    G = system_frf(sys_, frf.freqs_hz, FS)
    assert frf.meta["grouping"] == "line" and frf.freqs_hz.size == bins.size
    assert np.allclose(frf.freqs_hz, bins * FS / N)
    # round-off of a 256-point FFT and a 6x6 solve of O(1) numbers: ~1e-13
    assert np.max(np.abs(frf.G - G)) < 1e-10 * np.max(np.abs(G))
    assert np.max(frf.std) < 1e-10 * np.max(np.abs(G))


def test_orthogonal_noise_free_static_gain_exact_for_every_order():
    # a constant G satisfies the smoothness assumption of any order exactly
    D = np.random.default_rng(2).standard_normal((6, 6)) + 3 * np.eye(6)
    N, bins = 512, np.arange(3, 3 + 6 * 12)
    lines = {DOFS[d]: bins[d::6] for d in range(6)}
    u = multisine({d: bins[d::6] for d in range(6)}, N, 3, 1.0, 7)
    sp = periodic_spectra(u, u @ D.T, N, N, 2, lines, fs=FS)
    for order in (0, 1, 2):
        frf = estimate_frf([sp], order=order)
        assert frf.meta["grouping"] == "adjacent-lines"
        assert frf.freqs_hz.size == bins.size // (6 * (order + 1))
        assert np.max(np.abs(frf.G - D)) < 1e-10 * np.max(np.abs(D))


# --------------------------------------------------------------------- noisy
def test_noisy_sequential_std_is_the_scatter():
    # 10 independent repetitions: the stated std must predict the spread of the error
    sys_ = random_system(3)
    N, bins = 256, np.arange(2, 120, 4)
    errs, stds = [], []
    for rep in range(10):
        frf = estimate_frf(sequential(sys_, bins, N, 1, 8, seed=20 + 10 * rep, noise=0.3))
        errs.append(frf.G - system_frf(sys_, frf.freqs_hz, FS))
        stds.append(frf.std)
    ratio = np.sqrt(np.mean(np.abs(np.array(errs)) ** 2) / np.mean(np.array(stds) ** 2))
    # 10 x 30 x 36 errors: the rms ratio is 1 to ~2 %; first-order propagation and the
    # bias of 1/std^2 with 7-dof variances allow +-15 %
    assert 0.85 < ratio < 1.15, ratio


def test_closed_loop_sequential_matches_the_sampled_model(quad):
    """Velocity law closed, ground motion and OSEM noise on: Y U^-1 of the total drive
    is the open-loop ZOH plant, within its own uncertainty."""
    N, settle, P = 1024, 3, 8
    bins = np.arange(2, 49)                          # 0.5 .. 12 Hz, every 0.25 Hz
    specs = []
    for d in range(6):
        u, y = closed_loop(quad, multisine({d: bins}, N, settle + P, 1e-3, 40 + d), 10 + d)
        specs.append(periodic_spectra(u, y, N, settle * N, P, {DOFS[d]: bins}, fs=FS))
    frf = estimate_frf(specs)
    G = sampled_plant_frf(quad.model, frf.freqs_hz, FS)
    share, n = within(frf, G)
    assert n > 0.5 * frf.G.size, n                # most rows are high-coherence
    assert share >= SHARE, share
    # the diagonal is measured to a few per cent or better on the high-coherence rows
    rel = frf.std[:, range(6), range(6)] / np.abs(frf.G[:, range(6), range(6)])
    assert np.median(rel[frf.coherence > 0.9]) < 0.05


def test_closed_loop_orthogonal_smooth_band_and_its_failure_near_resonances(quad):
    N, settle, P = 4096, 2, 6
    # 14-30 Hz: above the last mode (12.5 Hz), G is a smooth mass line
    bins = np.arange(int(14 * N / FS), int(30 * N / FS))
    lines = {d: bins[d::6] for d in range(6)}
    u, y = closed_loop(quad, multisine(lines, N, settle + P, 3e-2, 60), 61)
    sp = periodic_spectra(u, y, N, settle * N, P, {DOFS[d]: b for d, b in lines.items()},
                          fs=FS)
    frf = estimate_frf([sp], order=2)
    share, n = within(frf, sampled_plant_frf(quad.model, frf.freqs_hz, FS))
    assert frf.meta["grouping"] == "adjacent-lines" and n > 0
    assert share >= SHARE, share
    # among the resonances (0.3-6 Hz, Q 1e6 open loop) G changes within a group: the
    # bias is far outside the noise-only std -- the documented failure of the design
    bins = np.arange(int(0.2 * N / FS), int(6 * N / FS))
    lines = {d: bins[d::6] for d in range(6)}
    u, y = closed_loop(quad, multisine(lines, N, settle + P, 3e-3, 62), 63)
    sp = periodic_spectra(u, y, N, settle * N, P, {DOFS[d]: b for d, b in lines.items()},
                          fs=FS)
    frf = estimate_frf([sp], order=0)
    share, _ = within(frf, sampled_plant_frf(quad.model, frf.freqs_hz, FS), coh_min=0.0)
    assert share < 0.9, share


# --------------------------------------------------------------------- Welch
def test_welch_on_noise_input():
    sys_ = random_system(4)
    rng = np.random.default_rng(9)
    n = 256 * 256
    u = rng.standard_normal((n, 6))
    y = run_system(sys_, u) + 0.2 * rng.standard_normal((n, 6))
    frf = frf_welch(u, y, FS, 512)
    G = system_frf(sys_, frf.freqs_hz, FS)
    assert frf.method == "welch-h1" and frf.G.shape == (256, 6, 6)
    share, n_hi = within(frf, G, coh_min=0.0)
    # the std is the asymptotic (many-segment) formula with an overlap correction; 255
    # segments make it accurate to a few per cent, and the 2.2e4 elements give the
    # share to +-0.2 %
    assert share >= SHARE, share
    assert np.all((frf.coherence >= 0) & (frf.coherence <= 1))
    # noise-free output: coherence 1 but for the leakage of the segment edges (the
    # ~10-sample responses of |z| <= 0.7 poles cut by a 512-sample window: ~1e-3)
    clean = frf_welch(u, run_system(sys_, u), FS, 512)
    assert np.min(clean.coherence) > 0.99


# ---------------------------------------------------------------- containers
def test_frf_json_and_npz_round_trip(tmp_path):
    sys_ = random_system(5)
    frf = estimate_frf(sequential(sys_, np.arange(4, 60, 8), 256, 1, 3, seed=1, noise=0.1))
    doc = json.loads(json.dumps(frf.to_json()))
    assert doc["schema"] == "quad-ident-frf/1" and doc["dofs"] == list(DOFS)
    assert np.array(doc["G"]["re"]).shape == (frf.freqs_hz.size, 6, 6)
    back = Frf.from_json(doc)
    assert np.array_equal(back.G, frf.G) and np.array_equal(back.std, frf.std)
    for name in ("f.json", "f.npz"):
        again = Frf.load(frf.save(tmp_path / name))
        assert np.array_equal(again.G, frf.G) and again.meta == frf.meta
    with pytest.raises(IdentError, match="not a quad-ident-frf/1"):
        Frf.from_json({"schema": "other"})


def test_bad_arrays():
    u = np.zeros((1000, 6))
    with pytest.raises(IdentError, match=r"shape \(n, 6\)"):
        periodic_spectra(u[:, :5], u[:, :5], 100, 0, 2, [3])
    bad = u.copy()
    bad[17, 2] = np.nan
    with pytest.raises(IdentError, match="non-finite samples .* first at sample 17"):
        periodic_spectra(bad, u, 100, 0, 2, [3])
    with pytest.raises(IdentError, match="record too short"):
        periodic_spectra(u, u, 100, 0, 20, [3])
    with pytest.raises(IdentError, match="periods >= 2"):
        periodic_spectra(u, u, 100, 0, 1, [3])
    with pytest.raises(IdentError, match="1 <= k < N/2"):
        periodic_spectra(u, u, 100, 0, 2, [50])
    with pytest.raises(IdentError, match="unknown DOF"):
        periodic_spectra(u, u, 100, 0, 2, {"X": [3]})
    # only L excited: no frequency where all six inputs are
    sp = periodic_spectra(np.ones((1000, 6)), u, 100, 0, 2, {"L": [3, 4, 5]})
    with pytest.raises(IdentError, match="all six inputs"):
        estimate_frf([sp])
    with pytest.raises(IdentError, match="no periodic records"):
        estimate_frf([])
    with pytest.raises(IdentError, match="Welch segments"):
        frf_welch(u[:300], u[:300], FS, 256)


# ------------------------------------------------------------------ bag path
def write_bag(path, segments, fs=FS, osem_names=OSEM_NAMES, topics=("osem", "drive", "events"),
              gap_at=None, suspension=None, drive_names=OSEM_NAMES):
    """A suite-like bag: osem / drive JointStates (drive stamped with the osem sample it
    answers) and excitation events. segments: list of (u Euler (n, 6), y Euler (n, 6),
    start event or None) laid end to end; ``suspension``'s OSEM geometry (the quad)."""
    from quad_msgs_tools.bag import BagWriter
    from quad_msgs_tools.messages import JointStateBatchEncoder, json_to_string
    from quad_plant_sim import suspension as qsus
    geo = qsus.load(suspension or qsus.DEFAULT_SUSPENSION).geometry
    T = geo.euler_to_osem()
    enc_o = JointStateBatchEncoder(osem_names, "position")
    enc_d = JointStateBatchEncoder(drive_names, "effort")
    t0_ns, step = 1_000_000_000, int(round(1e9 / fs))
    with BagWriter(path) as w:
        for key, typ in (("osem", "sensor_msgs/msg/JointState"),
                         ("drive", "sensor_msgs/msg/JointState"),
                         ("events", "std_msgs/msg/String")):
            if key in topics:
                w.add_topic(f"/quad/{key}", typ)
        k0 = 0
        for u, y, ev in segments:
            n = u.shape[0]
            idx = np.arange(k0, k0 + n)
            if gap_at is not None:
                idx = idx[~np.isin(idx, np.atleast_1d(gap_at))]
            stamps = t0_ns + idx * step
            sel = idx - k0
            with np.errstate(invalid="ignore"):      # the non-finite test's inf
                osem = y[sel] @ T.T
            coil = u[sel] @ np.linalg.inv(T)          # T.T f = u
            if ev is not None and "events" in topics:
                start = dict(ev, type="excitation", state="start", t=(t0_ns + k0 * step) * 1e-9)
                w.write_message("/quad/events", int(stamps[0]) - 1, json_to_string(start))
            for s, ro, rd in zip(stamps, enc_o.encode(stamps, osem), enc_d.encode(stamps, coil)):
                if "osem" in topics:
                    w.write("/quad/osem", int(s), ro)
                if "drive" in topics:
                    w.write("/quad/drive", int(s) + 1000, rd)
            if ev is not None and "events" in topics:
                end = {"type": "excitation", "state": "end",
                       "t": (t0_ns + (k0 + n) * step) * 1e-9}
                w.write_message("/quad/events", int(stamps[-1]) + 2, json_to_string(end))
            k0 += n
    return path


def bag_segments(sys_, N=256, settle=1, P=4, bins=np.arange(2, 100, 7)):
    segs = [(np.zeros((300, 6)), np.zeros((300, 6)), None)]          # quiet lead-in
    for d in range(6):
        u = multisine({d: bins}, N, settle + P, 1.0, 70 + d)
        ev = {"kind": "multisine", "dofs": [DOFS[d]], "period_samples": N,
              "settle_periods": settle, "periods": P,
              "lines_hz": {DOFS[d]: (bins * FS / N).tolist()}}
        segs.append((u, run_system(sys_, u), ev))
        segs.append((np.zeros((100, 6)), np.zeros((100, 6)), None))
    return segs


def test_bag_sequential_records_and_cli(tmp_path, capsys):
    sys_ = random_system(6)
    bag = write_bag(tmp_path / "bag", bag_segments(sys_))
    data = load_bag(bag)
    assert data.fs == pytest.approx(FS, rel=1e-9) and len(data.records) == 6
    assert all(r.periodic and r.dofs == [d] for r, d in zip(data.records, DOFS))
    frf = estimate_from_bag(data)
    G = system_frf(sys_, frf.freqs_hz, FS)
    # the Euler conversion round trip (T and inv(T), cond ~ 10^1..2) costs ~1e-13
    assert np.max(np.abs(frf.G - G)) < 1e-8 * np.max(np.abs(G))
    assert cli.main(["tf", str(bag), "--json", "--plots", str(tmp_path / "plots"),
                     "--save", str(tmp_path / "f.npz")]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["schema"] == "quad-ident-frf/1" and len(doc["summary"]) == 6
    assert doc["summary"][0]["lines"] == 14
    assert all((tmp_path / "plots" / p).is_file() for p in ("tf_diagonal.png", "tf_matrix.png"))
    assert np.array_equal(Frf.load(tmp_path / "f.npz").G, frf.G)
    assert cli.main(["tf", str(bag)]) == 0
    text = capsys.readouterr().out
    assert "DOF" in text and len(text.strip().splitlines()) == 8


def test_bag_of_a_layout_with_its_own_names(tmp_path):
    # the small triple's topics carry T1 T2 T3 LF RT SD; its geometry converts them
    triple = ("T1", "T2", "T3", "LF", "RT", "SD")
    sys_ = random_system(9)
    segs = bag_segments(sys_, bins=np.arange(2, 30, 7))
    bag = write_bag(tmp_path / "bag", segs, osem_names=triple, drive_names=triple,
                    suspension="small_triple")
    frf = estimate_from_bag(load_bag(bag, suspension="small_triple"))
    G = system_frf(sys_, frf.freqs_hz, FS)
    assert np.max(np.abs(frf.G - G)) < 1e-8 * np.max(np.abs(G))
    # the same stream is not the quad's: refused, naming the quad's channels
    with pytest.raises(IdentError, match=r"not the suspension's OSEM channels \['F1'"):
        load_bag(bag)


def test_bag_noise_record_uses_welch(tmp_path):
    sys_ = random_system(7)
    u = np.random.default_rng(3).standard_normal((256 * 64, 6))
    bag = write_bag(tmp_path / "bag", [(u, run_system(sys_, u), {"kind": "noise",
                                                                 "dofs": list(DOFS)})])
    frf = estimate_from_bag(load_bag(bag))
    assert frf.method == "welch-h1"
    G = system_frf(sys_, frf.freqs_hz, FS)
    # noise-free, so only the leakage of 31 Hann segments of 1024 samples is left: it
    # measured 1.7 % of the largest element; a wrong basis or scale would be O(1)
    assert np.max(np.abs(frf.G - G)) < 0.05 * np.max(np.abs(G))


def _err(tmp_path, capsys, bag, match):
    with pytest.raises(IdentError, match=match):
        load_bag(bag)
    assert cli.main(["tf", str(bag)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("quad-ident: ") and err.count("\n") == 1, err


def test_bag_errors(tmp_path, capsys):
    sys_ = random_system(8)
    segs = bag_segments(sys_, bins=np.arange(2, 30, 7))
    _err(tmp_path, capsys, tmp_path / "missing", "does not exist")
    (tmp_path / "junk.mcap").write_bytes(b"\x89MCAP0\r\n" + b"garbage" * 50)
    _err(tmp_path, capsys, tmp_path / "junk.mcap", "junk.mcap")
    _err(tmp_path, capsys, write_bag(tmp_path / "nodrive", segs, topics=("osem", "events")),
         "missing topic.*/quad/drive")
    _err(tmp_path, capsys, write_bag(tmp_path / "noev", [(s[0], s[1], None) for s in segs]),
         "no excitation events")
    # record 1 spans samples 300..1579 (settle 300..555, measured periods of 256 after):
    # a gap in three of its four measured periods leaves one, too few for a scatter
    _err(tmp_path, capsys, write_bag(tmp_path / "gap", segs, gap_at=[700, 1000, 1300]),
         "leave 1 complete measured period")
    bad = [(s[0], s[1].copy(), s[2]) for s in segs]
    bad[1][1][40, 3] = np.inf
    _err(tmp_path, capsys, write_bag(tmp_path / "inf", bad), "non-finite osem or drive")
    short = [(s[0], s[1], s[2]) for s in segs[:2]]
    short[1] = (short[1][0][:600], short[1][1][:600], short[1][2])
    _err(tmp_path, capsys, write_bag(tmp_path / "short", short), "needs 1280 samples")


def test_bag_record_with_missing_samples_drops_only_their_periods(tmp_path):
    """A recorder that lagged loses samples; the periods they fall in are dropped and the
    others give the same FRF (noise-free steady state: every period is the same)."""
    sys_ = random_system(6)
    segs = bag_segments(sys_)
    full = estimate_from_bag(load_bag(write_bag(tmp_path / "full", segs)))
    # record 1: settle 300..555, measured periods 556.., 812.., 1068.., 1324..1579;
    # gaps in the settle period (no effect) and in the second measured period
    data = load_bag(write_bag(tmp_path / "gaps", segs, gap_at=[400, 401, 900]))
    assert data.records[0].periods_used == [0, 2, 3]
    assert data.records[1].periods_used is None
    assert any("periods [1] dropped, 3 used" in p for p in data.problems)
    frf = estimate_from_bag(data)
    # the same numbers up to the average's rounding over 3 instead of 4 periods
    assert np.max(np.abs(frf.G - full.G)) < 1e-9 * np.max(np.abs(full.G))
    off = [(s[0], s[1], dict(s[2], lines_hz={"L": [1.2345]}) if s[2] else None)
           for s in segs]
    with pytest.raises(IdentError, match="not on the DFT grid"):
        estimate_from_bag(load_bag(write_bag(tmp_path / "offgrid", off)))


def test_help_needs_no_ros(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["tf", "--help"])
    assert e.value.code == 0 and "BAG" in capsys.readouterr().out
