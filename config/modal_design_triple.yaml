# Modal damping design for the triple example suspension (config/triple_example.yaml):
# the quad's file (modal_design.yaml) with its own suspension, n_undamped and R values.
# Use: quad-design modal --family all --config modal_design_triple.yaml
# Read by quad_damping.modal (load_modal_config) and quad_damping.modal_study.
modal:
  # The suspension this design is for (a config/ file of quad_plant_sim).
  suspension: triple_example.yaml

  # All 18 modes are damped. The paper leaves the quad's two highest (8.8 Hz bounce,
  # 12.5 Hz roll) undamped; this triple's two highest (4.28 Hz V, 5.10 Hz R) sit next to
  # the damped band, and left undamped the estimators' spillover drives them unstable
  # (closed-loop poles +0.048 and +0.004 /s, found by quad_damping.robustness). Count.
  n_undamped: 0

  # Per-mode damping filter, Eq. (7) shape, shifted to each mode's frequency.
  filter:
    lp_ratio: 2.5          # low-pass pole pair at 2.5 x the mode frequency (paper Sec. V.A)
    lp_angle_deg: 10.0     # deg off the imaginary axis. Eq. (7) has 5.455 = 2 w sin(10 deg)
                           # at w = 2 pi 2.5 Hz; the text says 20 deg. We follow Eq. (7).
    notch_hz: 10.0         # Hz, notch at the start of the detection band (paper Sec. V.A)
    notch_depth: 10.0      # factor, notch depth (paper Sec. V.A)
    notch_q: 10.0          # Q of the notch zeros (paper): zeros 2.87 deg, poles 30 deg off axis

  # Per-mode target closed-loop damping ratio with full state information:
  # zeta_i = min(max_damping_ratio, 1 / (target_decay_time_s * omega_i)), i.e. the same
  # 1/e time for every mode, so lower modes get higher ratios (paper: "lower modes more").
  target_decay_time_s: 2.5   # s, design choice: margin under the 10 s goal for the estimator
  max_damping_ratio: 0.2     # paper Sec. V.A: modal cross-coupling small below 0.2
  min_damping_ratio: 0.0     # no floor

  # Estimator families: the Euler DOF kinds each owns (modes go to the family carrying the
  # largest share of their kinetic energy) and the measurement weight R of each of its
  # top-mass Euler channels, in the modal basis of unit-2-norm eigenvectors, Q = diag(1/w^2)
  # [s^2] on [q; q']. Paper Sec. V.B: L, V and Y alone (scalar R), T/R/P together
  # (diagonal R). R [m^2 or rad^2 per unit of Q] from `quad-design modal --family all` on
  # the nominal quad (quad_aligo.yaml); see docs/modal.md for how it relates to the
  # paper's R = 0.06.
  # Which modal states carry Q = diag(1/omega_i^2) [s^2]: both (positions and velocities,
  # our reading of paper Sec. V.B), position or velocity.
  Q_states: both
  families:
    # R from `quad-design modal --family all --config modal_design_triple.yaml`
    # (2026-12-12). The Table I limits are the quad's test-mass requirements: with one
    # isolation stage fewer the triple cannot meet the x limit (L: best J 15.4, 1/e 27 s,
    # 2.8e-20 m/rtHz at 10 Hz) nor quite TRP (J 2.7: P 1.17e-17 rad/rtHz, 1/e 11.7 s).
    L:   {dofs: [L],       R: 3.38e-1}                      # J = 15.4 (limits not met, see above)
    V:   {dofs: [V],       R: 5.38e-3, target_decay_time_s: 6.0}  # J = 0.50: 1/e 6.06 s
    Y:   {dofs: [Y],       R: 4.74e-3}                      # J = 0.13: 1/e 2.61 s
    TRP: {dofs: [T, R, P], R: [4.90e-5, 1.65e-3, 3.83e-3]}  # J = 2.72 (see above)

  study:
    decay_time_goal_s: 10.0      # s, 1/e damping time goal (paper Sec. II, Eq. 12 normalisation)
    noise_frequency_hz: 10.0     # Hz, where the sensor-noise contribution is evaluated (paper Sec. V.B)
    # Table I of the paper: test-mass noise limits at 10 Hz [m/sqrt(Hz), rad/sqrt(Hz)];
    # roll (R) has no limit of its own.
    limits_at_10hz: {L: 1.0e-20, T: 1.0e-17, V: 1.0e-17, P: 1.0e-17, Y: 1.0e-17}
    horizon_s: 150.0             # s, impulse-response length for the settling times
    dt_s: 0.05                   # s, time step of that response (an analytic modal sum,
                                 # so dt only sets where the 2 % crossing is interpolated)
    R_grid: [-5.0, 2.0, 29]      # log10(R) from, to, number of points (the Fig. 4 sweep)
    max_evaluations: 60          # Nelder-Mead budget for the diagonal R of multi-channel families
    cost_cap: 1000.0             # each cost term is capped here (unsettled or unstable loops)
