# Named gain states of the damping laws: per-DOF multipliers (dimensionless) applied to
# every law's Euler output, on top of the design gains of config/multimode_design.yaml
# (and of the modal laws). Read by quad_damping.laws (make_controller, LawSwitcher).
gain_states:
  safe:           # all loops open: zero drive (supervisor SAFE / TRIPPED)
    {L: 0.0, T: 0.0, V: 0.0, R: 0.0, P: 0.0, Y: 0.0}
  damping:        # fast, high gain: the nominal designs as optimised (design choice: 1.0)
    {L: 1.0, T: 1.0, V: 1.0, R: 1.0, P: 1.0, Y: 1.0}
  damped:         # low noise once the suspension has settled: reduced gains.
    # From quad_damping.multimode_study.damped_multipliers() on the saved designs: for
    # each DOF the smallest multiplier of 1.0, 0.9, ..., 0.3 with which every multi-mode
    # law that settles at all stays within 1.25 x its nominal settling time (SISO,
    # family plant). The 10 Hz sensor noise at the test mass falls by the same factor
    # (loop gain << 1 there). Worst slowdowns found: L 1.11, T 1.20, V 1.11, R 1.16,
    # P 1.20, Y 1.22. Re-derive after re-running the design.
    {L: 0.9, T: 0.8, V: 0.9, R: 0.5, P: 0.8, Y: 0.8}

# Coil force limit applied by every law after the actuation matrix, per coil [N].
# ASSUMPTION: the public parameter set gives no coil-driver range; 1 N is far above the
# damping drive with ground motion (~1e-3 N) and catches runaway outputs.
output_limit_n: 1.0

# Default bumpless ramp of law / gain-state switches [s]. Design choice: several periods
# of the lowest mode (0.33 Hz, ~3 s) so the cross-fade excites nothing.
ramp_time_s: 10.0
