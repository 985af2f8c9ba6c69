# Modal design of small triple example (3 kg stages) (suspensions/small_triple/suspension.yaml), part of a design bundle (bundle.yaml).
# Inputs: config/modal_design.yaml (units and sources there) with this suspension,
# its undamped modes (n_undamped, count, from its damped_below_hz) and its noise
# limits (study.limits_at_10hz); families' R [m^2 or rad^2 per unit of Q]
# optimised by `quad-design bundle --suspension suspensions/small_triple/suspension.yaml --rate 256` (Eqs. 12-13; J per family: L 0.0583, V 0.362, Y 0.0615, TRP 0.692).
modal:
  suspension: suspensions/small_triple/suspension.yaml
  n_undamped: 2
  filter: {lp_ratio: 2.5, lp_angle_deg: 10.0, notch_hz: 10.0, notch_depth: 10.0, notch_q: 10.0}
  target_decay_time_s: 2.5
  max_damping_ratio: 0.2
  min_damping_ratio: 0.0
  Q_states: both
  families:
    L:
      dofs: [L]
      R: 0.000198
    V:
      dofs: [V]
      R: 0.0147
      target_decay_time_s: 6.0
    Y:
      dofs: [Y]
      R: 0.000976
    TRP:
      dofs: [T, R, P]
      R: [0.00176, 0.001, 0.000993]
  study:
    decay_time_goal_s: 10.0
    noise_frequency_hz: 10.0
    limits_at_10hz: {L: 1.0e-16, T: 1.0e-15, V: 1.0e-15, P: 1.0e-14, Y: 1.0e-14}
    horizon_s: 150.0
    dt_s: 0.05
    R_grid: [-5.0, 2.0, 29]
    max_evaluations: 60
    cost_cap: 1000.0
