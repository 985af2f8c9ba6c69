"""Swapping the design bundle at run time (issue 16, "Re-tune"), pure core.

:meth:`NodeLawStack.prepare_swap` / :meth:`NodeLawStack.swap` on the quad in closed
loop with the plant simulator (the order of one sample as in the nodes: read, step the
stack, apply): a swap to the same designs changes nothing, to the bit; a swap to other
designs is pre-rolled and cross-faded with the cross-fade's bound on every sample; a
bundle for another suspension, a corrupt one and a fit of another plant (or with moved
OSEMs) are refused with the reason and leave the stack as it was; a bundle made for a
suspension fitted from the quad is accepted and its laws use the fitted model.

The fitted suspension is a fake until quad_plant_sim's fitted files are in: the quad
with its L1 mass 1 % off, whose ``fitted_from`` (and the load-time check's
``nominal_fingerprint``) say it was fitted from the quad; its bundle is the shipped
designs described for it (``describe_bundle``), so no design is run here.
"""

import shutil

import numpy as np
import pytest
import yaml

from quad_msgs_tools.paths import config_dir
from quad_plant_sim import suspension as qsus
from quad_plant_sim.simulator import PlantSimulator

from quad_damping.control import ControllerError
from quad_damping.control.bundle import BUNDLE_FILE, DESIGN_FILES, check_bundle, match_bundle
from quad_damping.control.stack import NodeLawStack
from quad_damping.control.switching import SwitchError
from quad_damping.design.bundle import describe_bundle

FS = 256.0
CONFIG = config_dir().resolve()
QUAD = qsus.load("quad_aligo.yaml")
#: Floating-point slack of the cross-fade bound, relative to the largest drive: each
#: output is (1 - a) u_old + a u_new (3 roundings, <= 3 * 2**-53 of the largest term),
#: a difference of two of them at most twice that (~7e-16); 1e-14 leaves a margin.
ROUND = 1e-14


def _copy_bundle(dst, src=CONFIG):
    dst.mkdir(parents=True, exist_ok=True)
    for name in (BUNDLE_FILE, *DESIGN_FILES.values()):
        shutil.copy(src / name, dst / name)
    return dst


def _scaled_gains(dst, law, factor):
    """A copy of the shipped bundle with every DOF's ``law`` gain times ``factor`` (the
    same plant: bundle.yaml's fingerprint stays the quad's)."""
    _copy_bundle(dst)
    p = dst / DESIGN_FILES["multimode"]
    doc = yaml.safe_load(p.read_text())
    for d in doc["designs"][law].values():
        d["gain"] *= factor
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    return dst


def _fitted_file(path, osems=None):
    """The quad with its L1 mass 1 % off, beside the shipped layout (or ``osems``)."""
    doc = yaml.safe_load(QUAD.path.read_text())
    doc["suspension"]["stages"][1]["mass_kg"] *= 1.01
    doc["suspension"]["osems"] = str(osems or QUAD.osem_path)
    doc["suspension"]["control"].pop("designs", None)
    path.write_text(yaml.safe_dump(doc))
    return path.resolve()


@pytest.fixture
def fake_fit(monkeypatch):
    """``register(path, nominal_fp)``: the suspension file ``path`` says it was fitted
    from the suspension of fingerprint ``nominal_fp`` (at FS)."""
    fits = {}
    orig = getattr(qsus.Suspension, "nominal_fingerprint", None)

    def nominal(self, fs):
        if self.path in fits:
            return fits[self.path]
        return orig(self, fs)

    monkeypatch.setattr(qsus.Suspension, "fitted_from",
                        property(lambda self: fits.get(self.path)), raising=False)
    monkeypatch.setattr(qsus.Suspension, "fitted_from_rate_hz",
                        property(lambda self: FS if self.path in fits else None), raising=False)
    monkeypatch.setattr(qsus.Suspension, "nominal_fingerprint", nominal, raising=False)

    def register(path, nominal_fp):
        fits[path] = nominal_fp
        return path
    return register


@pytest.fixture
def fitted(tmp_path, fake_fit):
    """(fitted suspension file, its bundle directory)."""
    f = fake_fit(_fitted_file(tmp_path / "fitted.yaml"), QUAD.fingerprint(FS))
    d = _copy_bundle(tmp_path / "fitted_bundle")
    describe_bundle(d, f, FS)
    return f, d


class Loop:
    """The quad closed on a stack: per sample read, step, apply (the nodes' order)."""

    def __init__(self, stack, seed=3):
        self.stack = stack
        self.sim = PlantSimulator(QUAD.model, QUAD.geometry, FS, seed=seed)
        self.sim.reset()
        self.sim.kick("L", 1e-3)       # a kick's decay: the drive moves on every sample
        self.u = []

    def run(self, n, each=None):
        for _ in range(n):
            y, _truth = self.sim.output()
            u = self.stack.step(y)
            if each is not None:
                each()
            self.u.append(np.array(u))
            self.sim.step(u)
        return np.array(self.u)


def _assert_fade_bound(u, uo, un, k0, n):
    """A swap started before sample ``k0``, pre-roll ``n`` and fade ``n`` samples: the
    drive is the old stack's in the pre-roll, the new stack's from the fade's end, and
    in the fade u_k = (1 - a_k) uo_k + a_k un_k, a_k = (k - k0 - n + 1) / n, so that
    |u_k - u_(k-1)| <= max(|uo_k - uo_(k-1)|, |un_k - un_(k-1)|) + |un - uo|_(k-1) / n
    on every sample: no step beyond the laws' own but the fade's share of their gap.
    Returns (largest drive step, largest step of either law) over the fade [N]."""
    np.testing.assert_array_equal(u[k0:k0 + n], uo[k0:k0 + n])      # pre-roll: old only
    np.testing.assert_array_equal(u[k0 + 2 * n:], un[k0 + 2 * n:])  # faded in: new only
    w = slice(k0 + n - 1, k0 + 2 * n + 1)                          # the fade and its edges
    du = np.abs(np.diff(u[w], axis=0))
    own = np.maximum(np.abs(np.diff(uo[w], axis=0)), np.abs(np.diff(un[w], axis=0)))
    gap = np.abs(un[w] - uo[w])[:-1] / n
    gap[-1] = 0.0                     # the last fade sample has a = 1 already
    slack = ROUND * np.abs(np.concatenate([u[w], uo[w], un[w]])).max()
    assert np.all(du <= own + gap + slack)
    return du.max(), own.max()


# ------------------------------------------------------------------------- same designs

@pytest.mark.parametrize("law", ["simple", "modal"])
def test_a_swap_to_the_same_designs_changes_the_drive_by_not_one_bit(tmp_path, law):
    a, b = _copy_bundle(tmp_path / "a"), _copy_bundle(tmp_path / "b")
    ref = Loop(NodeLawStack(FS, law=law, designs=str(a))).run(6 * int(FS))
    stack = NodeLawStack(FS, law=law, designs=str(a))
    loop = Loop(stack)
    loop.run(2 * int(FS))
    req = stack.prepare_swap(str(b))
    assert req.switcher is None and req.designs == b.resolve() and req.previous == a.resolve()
    stack.swap(req, ramp_time_s=1.0)
    u = loop.run(4 * int(FS))
    np.testing.assert_array_equal(u, ref)
    assert stack.bundle == b.resolve() and not stack.swapping and stack.swaps == 1
    # the shipped quad's own bundle named explicitly ('' before): the same designs too
    quad = NodeLawStack(FS, law=law)
    assert quad.prepare_swap(str(CONFIG)).switcher is None
    assert quad.prepare_swap("").switcher is None


# ------------------------------------------------------------------------ other designs

def test_a_swap_to_other_designs_is_pre_rolled_and_faded_in_without_a_step(tmp_path):
    """Every simple-law gain 1.25 x: the new stack runs in the shadow for a ramp time,
    then is cross-faded in; every sample keeps the cross-fade's bound (no step beyond
    the laws' own), and after the fade the drive is the new stack's alone."""
    new = _scaled_gains(tmp_path / "g", "simple", 1.25)
    stack = NodeLawStack(FS, law="simple", designs=str(_copy_bundle(tmp_path / "a")))
    loop = Loop(stack)
    k0, ramp = 2 * int(FS), 1.0
    n = int(ramp * FS)
    loop.run(k0)
    old_sw = stack.sw
    req = stack.prepare_swap(str(new))
    assert req.switcher is not None and req.fingerprint == QUAD.fingerprint(FS)
    assert not req.fitted and req.build_time_s < 5.0          # a generous bound (~0.05 s)
    stack.swap(req, ramp_time_s=ramp)
    assert stack.swapping and stack.ramping and stack.swap_time_left_s == 2 * ramp
    uo, un = [], []
    u = loop.run(3 * n + 10, each=lambda: (uo.append(old_sw.drive.copy()),
                                           un.append(req.switcher.drive.copy())))
    assert not stack.swapping and stack.sw is req.switcher and stack.bundle == new.resolve()
    pad = np.zeros((k0, 6))            # before the swap (not compared)
    step, own = _assert_fade_bound(u, np.vstack([pad, uo]), np.vstack([pad, un]), k0, n)
    assert step > 0
    # the new law really is 1.25 x the old one's gains
    np.testing.assert_allclose(stack.build("simple").design_gains,
                               1.25 * NodeLawStack(FS).build("simple").design_gains, rtol=1e-12)


def test_a_request_during_a_swap_reaches_both_stacks_and_a_second_swap_is_refused(tmp_path):
    new = _scaled_gains(tmp_path / "g", "simple", 1.25)
    stack = NodeLawStack(FS, law="simple", designs=str(_copy_bundle(tmp_path / "a")))
    loop = Loop(stack)
    loop.run(int(FS))
    stack.swap(stack.prepare_swap(str(new)), ramp_time_s=1.0)
    loop.run(int(1.5 * FS))                       # in the cross-fade
    with pytest.raises(ControllerError, match=r"a bundle swap to .* is running \(0\.5 s left\)"):
        stack.prepare_swap(str(tmp_path / "a"))
    assert stack.prepare(law="simple", gain_state="damped", gains={}).outgoing is not None
    # damping disabled during the swap: both stacks switch to off as a law switch does
    # (pre-roll and fade of 0.02 s each), so the drive is zero after 2 x 0.02 s, not at
    # the end of the swap
    stack.switch(stack.prepare("off", "damping", {}), ramp_time_s=0.02)
    u = loop.run(2 * int(round(0.02 * FS)))
    assert stack.swapping and np.all(u[-1] == 0.0)
    loop.run(int(FS))
    assert not stack.swapping and stack.law == "off" and stack.bundle == new.resolve()
    before = stack.prepare("simple", "damped", {})     # no swap running: for one stack
    stack.swap(stack.prepare_swap(str(tmp_path / "a")), 1.0)
    with pytest.raises(SwitchError, match="prepared before the bundle swap"):
        stack.switch(before, 1.0)
    assert stack.law == "off"


def test_a_swap_during_a_law_switch_fades_from_the_running_cross_fade(tmp_path):
    new = _scaled_gains(tmp_path / "g", "velocity", 1.25)
    stack = NodeLawStack(FS, law="simple", designs=str(_copy_bundle(tmp_path / "a")))
    loop = Loop(stack)
    loop.run(int(FS))
    stack.switch(stack.prepare("velocity", "damping", {}), ramp_time_s=1.0)
    loop.run(int(1.5 * FS))
    assert stack.sw.ramping
    old_sw, k0, n = stack.sw, len(loop.u), int(FS)
    req = stack.prepare_swap(str(new))
    stack.swap(req, ramp_time_s=1.0)
    uo, un = [], []
    u = loop.run(2 * n + 10, each=lambda: (uo.append(old_sw.drive.copy()),
                                           un.append(req.switcher.drive.copy())))
    pad = np.zeros((k0, 6))
    _assert_fade_bound(u, np.vstack([pad, uo]), np.vstack([pad, un]), k0, n)
    assert stack.law == "velocity" and stack.sw.active.name == "velocity"


def test_a_swap_at_once_and_a_reset_during_a_swap(tmp_path):
    new = _scaled_gains(tmp_path / "g", "simple", 1.25)
    stack = NodeLawStack(FS, law="simple", designs=str(_copy_bundle(tmp_path / "a")))
    req = stack.prepare_swap(str(new))
    stack.swap(req, ramp_time_s=0.0)
    assert not stack.swapping and stack.sw is req.switcher
    stack.swap(stack.prepare_swap(str(tmp_path / "a")), ramp_time_s=1.0)
    assert stack.swapping
    stack.reset()                 # an input gap: the swap ends, the new stack kept, reset
    assert not stack.swapping and stack.bundle == (tmp_path / "a").resolve()
    with pytest.raises(SwitchError, match="finite and >= 0"):
        stack.swap(stack.prepare_swap(str(new)), ramp_time_s=-1.0)
    assert not stack.swapping


# ------------------------------------------------------------------------- refusals

def test_another_suspensions_bundle_is_refused_in_one_line_and_nothing_changes():
    stack = NodeLawStack(FS, law="simple")
    ref = Loop(NodeLawStack(FS, law="simple")).run(int(FS))
    loop = Loop(stack)
    loop.run(int(FS) // 2)
    triple = qsus.load("small_triple").designs_dir
    with pytest.raises(ControllerError) as exc:
        stack.prepare_swap(str(triple))
    why = str(exc.value)
    assert "\n" not in why and "refusing to run another plant's designs" in why
    assert "'small triple example (3 kg stages)'" in why and "'aLIGO quad (2005 design model)'" in why
    np.testing.assert_array_equal(loop.run(int(FS) // 2), ref)
    assert not stack.swapping and stack.swaps == 0 and stack.bundle is None


def test_a_corrupt_bundle_is_refused_with_the_reason(tmp_path):
    stack = NodeLawStack(FS, law="modal")
    bad = _copy_bundle(tmp_path / "yaml")
    (bad / BUNDLE_FILE).write_text("bundle: {suspension: [unclosed\n")
    with pytest.raises(ControllerError, match=r"bundle\.yaml: cannot read"):
        stack.prepare_swap(str(bad))
    (bad / BUNDLE_FILE).write_text("bundle: {suspension: {name: x}, sample_rate_hz: 256}\n")
    with pytest.raises(ControllerError, match=r"missing \['fingerprint'\]"):
        stack.prepare_swap(str(bad))
    with pytest.raises(ControllerError, match="is not a design bundle"):
        stack.prepare_swap(str(tmp_path))
    # a design file that does not parse: refused when the law is built
    broken = _copy_bundle(tmp_path / "design")
    (broken / DESIGN_FILES["modal"]).write_text("modal: {families: 3}\n")
    with pytest.raises(ControllerError, match="modal"):
        stack.prepare_swap(str(broken))
    assert stack.swaps == 0 and not stack.swapping


# -------------------------------------------------------------------------- fitted

def test_a_bundle_for_a_suspension_fitted_from_the_quad_is_accepted(fitted):
    path, d = fitted
    fit = qsus.load(path)
    assert fit.fingerprint(FS) != QUAD.fingerprint(FS)
    m = match_bundle(d, "quad_aligo.yaml", FS)
    assert m.reason is None and m.fitted and m.design.path == path
    assert check_bundle(d, "quad_aligo.yaml", FS) is None          # the configure's check
    stack = NodeLawStack(FS, law="modal")
    loop = Loop(stack)
    loop.run(int(FS))
    req = stack.prepare_swap(str(d))
    assert req.fitted and req.fingerprint == fit.fingerprint(FS) and req.switcher is not None
    stack.swap(req, ramp_time_s=0.5)
    loop.run(int(FS) + 2)
    assert not stack.swapping and stack.design_suspension.path == path
    # the modal law runs the fitted model's modes, the node's (nominal) OSEM matrices
    law, nominal = stack.sw.active, NodeLawStack(FS).build("modal")
    f_fit, f_nom = (np.sort(m.frequencies_hz()) for m in (fit.model, QUAD.model))
    np.testing.assert_array_equal(np.sort(law.design.decomp.frequencies_hz), f_fit)
    assert not np.array_equal(f_fit, f_nom)
    np.testing.assert_array_equal(law.sensing, nominal.sensing)
    # a lifecycle configure of the node's parameters takes the same bundle again
    again = NodeLawStack(FS, law="modal", designs=str(d))
    assert again.design_suspension.path == path


def test_a_fit_of_another_suspension_or_with_moved_osems_is_refused(tmp_path, fake_fit):
    # fitted from some other plant: refused, the note says what it was fitted from
    other = fake_fit(_fitted_file(tmp_path / "other.yaml"), "sha256:0123456789abcdef")
    d = _copy_bundle(tmp_path / "other_bundle")
    describe_bundle(d, other, FS)
    why = check_bundle(d, "quad_aligo.yaml", FS)
    assert "refusing to run another plant's designs" in why
    assert "fitted from fingerprint sha256:0123456789abcdef" in why and "\n" not in why
    # fitted from the quad, but its F1 OSEM 1 mm further out in x
    geo = yaml.safe_load(QUAD.osem_path.read_text())
    geo["osems"]["F1"]["position_m"][2] += 1e-3       # still on the top mass
    lay = tmp_path / "moved_osems.yaml"
    lay.write_text(yaml.safe_dump(geo))
    moved = fake_fit(_fitted_file(tmp_path / "moved.yaml", osems=lay), QUAD.fingerprint(FS))
    d2 = _copy_bundle(tmp_path / "moved_bundle")
    describe_bundle(d2, moved, FS)
    stack = NodeLawStack(FS, law="simple")
    with pytest.raises(ControllerError, match=r"its OSEM layout is not .*OSEM F1 position"):
        stack.prepare_swap(str(d2))
    assert stack.swaps == 0
