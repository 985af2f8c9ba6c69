"""Modal law in the offline closed loop: PlantSimulator + LawSwitcher + ModalController.

Cross-checks the node's discrete realisation against the continuous design analysis.
"""

import warnings

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

from quad_damping.design import closedloop

from quad_damping.control import modal
from quad_damping.design import modal_study as ms

warnings.filterwarnings("ignore", category=scipy.signal.BadCoefficients)


@pytest.mark.parametrize("law", ["modal", "hybrid"])
def test_kick_response_matches_the_continuous_analysis(law):
    fs, T, size = 256.0, 40.0, 1e-3
    res = closedloop.simulate(law, T, fs, kick={"dof": "L", "size": size}, ground=False,
                              sensor_noise=False, gain_state="damping", ramp_time_s=0.0)
    x = res.channel("L3.L")
    assert np.all(np.isfinite(res.drive)) and np.max(np.abs(res.drive)) < 1.0   # no clipping
    # continuous closed loop of the same design, impulse of the same size on M0.L
    from quad_plant_sim.model import build_quad_model
    model = build_quad_model()
    plant = ms.plant_ss(model)
    design = modal.design_modal(model)
    if law == "modal":
        ctrl = design.closed_controller_ss()
        cl = ms.closed_loop(plant, ctrl)
        Ad = scipy.linalg.expm(cl["A"] / fs)
        z = cl["B_force"][:, 0] * size
        ref = np.empty_like(x)
        c = cl["C_pos"][model.dof_names.index("L3.L")]
        for k in range(x.size):
            ref[k] = c @ z
            z = Ad @ z
        err = np.max(np.abs(x - ref)) / np.max(np.abs(ref))
        assert err < 0.03, err
        print(f"max deviation of the simulated L3.L trace from the continuous analysis: {err:.4f}")
    # damped: the last 5 s are below 3 % of the peak (2 % settling ~25 s in the design)
    peak = np.max(np.abs(x))
    assert np.max(np.abs(x[-int(5 * fs):])) < 0.03 * peak


def test_switching_multimode_modal_hybrid_is_bumpless_with_ground_motion():
    fs = 256.0
    kw = dict(ground=True, sensor_noise=True, gain_state="damping", ramp_time_s=2.0, seed=3,
              switch_at=[{"t_s": 12.0, "law": "modal"}, {"t_s": 24.0, "law": "hybrid"}])
    res = closedloop.simulate("interrupted", 36.0, fs, kick={"dof": "L", "size": 1e-3}, **kw)
    quiet = closedloop.simulate("interrupted", 36.0, fs, **kw)
    assert [e["law"] for e in res.events if e["type"] == "switch"] == ["modal", "hybrid"]
    d = res.drive
    assert np.all(np.isfinite(d)) and np.max(np.abs(d)) < 1.0
    step = np.max(np.abs(np.diff(d, axis=0)), axis=1)
    for t_switch in (12.0, 24.0):
        k = int(t_switch * fs)
        # during the 2 s cross-fade the drive changes per sample no faster than in the
        # 2 s before it (a step at the switch would stand out by orders of magnitude)
        before = step[k - int(2 * fs):k - 1].max()
        assert step[k - 1:k + int(2 * fs)].max() < 3 * before
    # everything is linear and the noise streams are seeded: the difference of the two
    # runs is the kick's response alone, which the three laws in turn damp out (0.7 %
    # of the peak is left at 36 s; with the estimators started at their constant-input
    # steady state instead of zero it was 6 %)
    x = res.channel("L3.L") - quiet.channel("L3.L")
    peak = np.max(np.abs(x))
    assert peak > 1e-6
    assert np.max(np.abs(x[-int(2 * fs):])) < 0.03 * peak
