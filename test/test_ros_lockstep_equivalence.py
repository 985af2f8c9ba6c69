"""A lockstep closed-loop run through ROS (simulator and damping node as separate
processes) gives the same test-mass trace as the offline closed-loop simulator.

This is the proof that the nodes add no error: same seed, same law, same kick; the two
must agree to 1e-9 relative (in practice they agree to the last bit).
"""

import numpy as np
import pytest

from quad_msgs_tools.conventions import OSEM_NAMES, euler_channels
from quad_msgs_tools.ros_testing import ProcessGroup, RosHarness, TopicLog, unique_domain_id

pytestmark = [pytest.mark.ros, pytest.mark.slow]

FS = 256.0
SEED = 3
DURATION = 12.0
# Lockstep paces on the damping node only: the probe may lag behind the run, and a
# reliable keep-last writer or reader drops its oldest samples once a reader lags by more
# than its depth (a loaded CI run lost 1422 of 16896 drives at depth 1000). Every sample
# of the run is compared, so both sides keep the whole run.
DEPTH = int(DURATION * FS) + 16
KICK = (2.0, "L", 1e-3, "impulse")
NS = "/eq"


def ros_run(tmp_path, law, extra=()):
    domain = unique_domain_id(41)
    with ProcessGroup(domain, log_dir=str(tmp_path)) as procs, RosHarness(domain) as h:
        log = TopicLog(h.node("probe", namespace=NS), depth=DEPTH)
        # the probe's osem subscription is one of the two the simulator waits for
        log.joint_states("truth", euler_channels()).strings("events")
        log.joint_states("osem", OSEM_NAMES).joint_states("drive", OSEM_NAMES, "effort")
        procs.start("damping", "quad_damping.nodes.damping_node", ros_args=[
            "-r", f"__ns:={NS}", "-p", f"sample_rate_hz:={FS}", "-p", f"control_law:={law}",
            "-p", "use_sim_time:=true", "-p", "output_limit_n:=100.0",
            "-p", f"history_depth:={DEPTH}", *extra])
        # the probe must hear the damping node before the run starts (no lost drives)
        assert h.spin_until(lambda: h.nodes[0].count_publishers(f"{NS}/drive") > 0, 60), \
            procs.output("damping")
        procs.start("sim", "quad_plant_sim.sim_node", ros_args=[
            "-r", f"__ns:={NS}", "-p", "mode:=lockstep", "-p", f"sample_rate_hz:={FS}",
            "-p", f"seed:={SEED}", "-p", f"duration_s:={DURATION}",
            "-p", f"kicks:=['{KICK[0]}:{KICK[1]}:{KICK[2]}:{KICK[3]}']",
            "-p", "wait_for_subscribers:=2", "-p", "lockstep_timeout_s:=10.0",
            "-p", "wait_for_event_readers:=1", "-p", f"history_depth:={DEPTH}",
            "-p", "exit_when_done:=true"])
        ok = h.spin_until(lambda: log.events("events", "run_complete"), 240)
        assert ok, (f"running: {procs.alive()}\n{log.summary()}\n[sim]\n{procs.output('sim')}"
                    f"\n[damping]\n{procs.output('damping')}")
        done = log.events("events", "run_complete")[0]
        assert done["missed_cycles"] == 0, "a lockstep miss breaks the equivalence"
        # every sample was sent and is kept (reliable, depth of the run): wait for the
        # probe to have taken them all, not for a fixed time (a loaded run had 187
        # drives still queued after 0.5 s)
        n_run = int(done["samples"])
        assert h.spin_until(lambda: all(len(log.arrays[t]) >= n_run
                                        for t in ("truth", "osem", "drive")), 60), log.summary()
        X, stamps = log.array("truth")
        Y, _ = log.array("osem")
        U, _ = log.array("drive")
        sim_exit = procs.wait("sim", 60)          # exit_when_done: it ends by itself
        codes = procs.stop()
        out = procs.output("sim")
    assert sim_exit == 0, out
    assert codes == {"damping": 0, "sim": 0}
    return X, stamps, Y, U


def offline_run(law, **kw):
    from quad_damping.design import closedloop
    t, dof, size, kind = KICK
    return closedloop.simulate(law, DURATION, FS, seed=SEED,
                               kick={"dof": dof, "size": size, "kind": kind, "t_s": t}, **kw)


@pytest.mark.parametrize("law", ["simple", "hybrid"])
def test_lockstep_equals_offline(tmp_path, law):
    compare(tmp_path, law)


def compare(tmp_path, law, extra=(), **offline):
    X, stamps, Y, U = ros_run(tmp_path, law, extra)
    n = int(round(DURATION * FS))
    assert X.shape == (n, 24)
    assert np.array_equal(stamps, np.round(np.arange(n) * 1e9 / FS).astype(np.int64))
    ref = offline_run(law, **offline)
    Xr = np.asarray(ref.truth)
    assert Xr.shape == X.shape
    # where do the two first differ (reported if they do)
    diff = np.flatnonzero(np.any(U != ref.drive, axis=1)) if U.shape == ref.drive.shape else [0]
    first = int(diff[0]) if len(diff) else None
    assert Y.shape == ref.osem.shape and U.shape == ref.drive.shape
    np.testing.assert_allclose(Y, ref.osem, rtol=1e-9, atol=1e-9 * np.abs(ref.osem).max(),
                               err_msg=f"osem differs; first drive difference at sample {first}")
    np.testing.assert_allclose(U, ref.drive, rtol=1e-9, atol=1e-9 * np.abs(ref.drive).max(),
                               err_msg=f"drive differs from sample {first}")
    names = euler_channels()
    for stage in ("L3", "M0"):
        for i, name in enumerate(names):
            if not name.startswith(stage):
                continue
            scale = np.max(np.abs(Xr[:, i]))
            err = np.max(np.abs(X[:, i] - Xr[:, i]))
            assert err <= 1e-9 * scale, f"{name}: max error {err:.3e} of peak {scale:.3e}"
    # the kick visibly moved the suspension above the ground-driven motion (a trace of
    # zeros or of ground motion alone would prove less)
    k = int(KICK[0] * FS)
    for name in ("M0.L", "L3.L"):
        i = names.index(name)
        assert np.max(np.abs(X[k:, i])) > 3 * np.max(np.abs(X[:k, i])), name
