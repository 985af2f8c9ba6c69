# Modal damping design (Strain & Shapiro 2012, Sec. V): filter shape, damping targets,
# estimator families and their LQR measurement weights R, and the R-sweep study.
# Read by quad_damping.modal (load_modal_config) and quad_damping.modal_study.
modal:
  # The suspension this design is for (a config/ file of quad_plant_sim).
  suspension: quad_aligo.yaml

  # The two highest modes of the whole suspension are not damped (paper Sec. V: "the two
  # highest-frequency modes need not be damped and are henceforth ignored"). Count, no unit.
  n_undamped: 2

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
  # the nominal quad (quad_aligo.yaml; 2026-12-12, families optimised in the order L, V,
  # Y, TRP, each with the others closed); see docs/modal.md for how it relates to the
  # paper's R = 0.06.
  # Which modal states carry Q = diag(1/omega_i^2) [s^2]: both (positions and velocities,
  # our reading of paper Sec. V.B), position or velocity.
  Q_states: both
  families:
    L:   {dofs: [L],       R: 1.01e-2}                      # J = 0.61: 1/e 5.65 s, 5.4e-21 m/rtHz at 10 Hz
    # V: target_decay_time_s [s] overrides the common one: with 2.5 s its optimum is
    # J = 1.50 (both terms just < 1); 6 s (lower gains, less 10 Hz noise) gives J < 1
    # (quad-design modal --family V; 1.5/2.5/4/6 s -> J 2.50/1.50/0.94/0.64).
    V:   {dofs: [V],       R: 6.18e-3, target_decay_time_s: 6.0}  # J = 0.64: 1/e 6.12 s, 5.1e-18 m/rtHz
    Y:   {dofs: [Y],       R: 1.27e-3}                      # J = 0.06: 1/e 2.46 s, 4.7e-19 rad/rtHz
    TRP: {dofs: [T, R, P], R: [6.53e-5, 2.21e-3, 1.38e-3]}  # J = 0.10: 1/e 2.81 s, P 1.4e-18 rad/rtHz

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
