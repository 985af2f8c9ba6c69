# Gain states of small triple example (3 kg stages) (suspensions/small_triple/suspension.yaml), part of a design bundle (bundle.yaml).
# Per-DOF multipliers (dimensionless) on every law's design gains. safe and damping:
# as config/gain_states.yaml; damped: multimode_study.damped_multipliers() on this
# bundle's designs (the smallest multiplier of 1.0 .. 0.3 with which every
# multi-mode law keeps its settling time within 1.25 x its nominal). output_limit_n
# [N] per coil and ramp_time_s [s]: as config/gain_states.yaml.
gain_states:
  safe: {L: 0.0, T: 0.0, V: 0.0, R: 0.0, P: 0.0, Y: 0.0}
  damping: {L: 1.0, T: 1.0, V: 1.0, R: 1.0, P: 1.0, Y: 1.0}
  damped: {L: 0.8, T: 0.8, V: 0.9, R: 0.9, P: 1.0, Y: 0.8}
output_limit_n: 1.0
ramp_time_s: 10.0
