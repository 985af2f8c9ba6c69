# Multi-mode damping (Strain & Shapiro 2012, Sec. VI): design inputs (hand-written, this
# first section) and the resulting designs (generated, the `designs:` section below the
# marker line). Read by quad_damping.laws (make_controller) and quad_damping.multimode_study.
#
# Units: frequencies in Hz; a root is a real frequency f (root at s = -2 pi f) or a
# resonant pair [f, Q]; module gains are dimensionless (unit-factor form, or the value at
# gain_at_hz; see quad_damping/filters.py). A channel's Euler force is
#   e = -gain * K(s) u,   u in m (L, T, V) or rad (R, P, Y),
# so `gain` is in N/m (L, T, V) or N m/rad (R, P, Y); for the velocity law K = s / (1 + s/w_p)
# and gain is a damping coefficient in N s/m or N m s/rad.
design_inputs:
  targets:
    phase_margin_deg: 30.0        # deg at the top unity-gain crossing (paper Sec. VI: "~30 deg")
    noise_frequency_hz: 10.0      # Hz, Table I limits are given at 10 Hz
    noise_limits:                 # test-mass ASD limits at 10 Hz (paper Table I)
      L: 1.0e-20                  # m/sqrt(Hz), Table I (x)
      T: 1.0e-17                  # m/sqrt(Hz), Table I (y)
      V: 1.0e-17                  # m/sqrt(Hz), Table I (z)
      R: 1.0e-17                  # rad/sqrt(Hz); ASSUMPTION: Table I has no roll limit (roll
                                  #   couples into x mechanically); we use the other angles' value
      P: 1.0e-17                  # rad/sqrt(Hz), Table I (pitch)
      Y: 1.0e-17                  # rad/sqrt(Hz), Table I (yaw)
    settle_level: 0.02            # fraction of the peak: Table II settles "to 2 %"
    noise_margin: 0.9             # design to 0.9 x the limit, so rounding in the saved design
                                  #   and discretisation keep it met (design choice)

  # The damping laws (paper Sec. VI, real roots unless [f, Q]):
  laws:
    simple:                       # "a zero no higher than 0.04 Hz, a pole at 40 Hz or higher"
      zeros: [0.04]               # Hz, paper
      poles: [40.0]               # Hz, paper
    truncated:                    # simple plus "an extra pole at 3.5 Hz"
      zeros: [0.04]               # Hz, paper
      poles: [40.0, 3.5]          # Hz, paper
    interrupted:                  # approximates a sqrt(f) law: pi/4 phase lead
      zeros: [0.04, 2.0]          # Hz, paper
      poles: [0.75, 4.5]          # Hz, paper
    resonant:                     # resonant zero pair and pole pair, "all with Q = 0.5"
      zeros: [[0.2, 0.5]]         # [Hz, Q], paper
      poles: [[1.5, 0.5]]         # [Hz, Q], paper

  # The paper's low-pass for the interrupted differentiator (yaw): complex poles at 6, 7,
  # 7.7 Hz with Q 3, 4.5, 7 and complex zeros at 9.5, 9.8, 9.8 Hz, all Q 3 (paper Sec. VI).
  # It is used as is for yaw/interrupted, and is the start point (shape) of every other
  # optimised low-pass. Extra stages (the paper: "up to 5 such filter stages") continue the
  # pattern (design choice): poles [8.2 Hz, Q 9], [8.6 Hz, Q 11], zeros [9.8 Hz, Q 3].
  paper_lowpass:
    poles: [[6.0, 3.0], [7.0, 4.5], [7.7, 7.0]]      # [Hz, Q], paper
    zeros: [[9.5, 3.0], [9.8, 3.0], [9.8, 3.0]]      # [Hz, Q], paper
    extra_poles: [[8.2, 9.0], [8.6, 11.0]]           # [Hz, Q], design choice (see above)
    extra_zeros: [[9.8, 3.0], [9.8, 3.0]]            # [Hz, Q], design choice

  # Optimiser of the generic low-pass (scipy.optimize Nelder-Mead, deterministic starts).
  # Free parameters: log gain, pole-frequency scale, zero-frequency scale, pole-Q scale.
  optimiser:
    stages: [3, 4, 5]             # numbers of pole/zero pair stages tried in turn (paper: up to 5)
    max_evaluations: 80           # per start, count
    gain_scan_points: 12          # count, coarse log scan of the gain (1e-2 .. 1e5) for the start
    start_pole_scales: [0.5, 0.7, 1.0]  # pole-frequency scales tried in that scan (dimensionless)
    stage_gain: 0.05              # add a stage only while it lowers the cost by >= 5 % (fraction)
    max_pole_hz: 40.0             # Hz, low-pass poles kept below this (realisable at 256 Hz)
    t_end_s: 200.0                # s, impulse-response horizon of the settling metric
    dt_s: 0.2                     # s, time step of the settling metric (modal sum, exact)
    pm_weight: 0.05               # 1/deg^2, penalty (30 - PM)^2 on settling-time ratio
    noise_weight: 20.0            # penalty per decade^2 above the noise limit

  # Velocity damping baseline (Fig. 7): an ideal derivative rolled off by one real pole so
  # the discrete law is realisable; the pole is far above every crossing.
  velocity:
    pole_hz: 50.0                 # Hz, design choice (below the 128 Hz Nyquist of 256 Hz)
    sweep_min: 0.1                # N s/m (N m s/rad), lowest damping coefficient of the sweep
    sweep_max: 100000.0           # N s/m, highest
    sweep_points: 49              # count, log spaced
    refine_points: 41             # count, dense grid between the best point's neighbours
    t_end_s: 300.0                # s, impulse-response horizon
    dt_s: 0.05                    # s

  # Paper figures used in the comparisons (reported next to the model's numbers).
  paper:
    velocity_settling_time_s: 18.0      # s, Fig. 7 / Sec. VI
    velocity_decay_time_s: 4.5          # s, Sec. VI
    velocity_damping_kg_per_s: 55.0     # kg/s as quoted (unit evidently differs, see docs)
    yaw_settling_time_s: {simple: 43.0, truncated: 42.0, interrupted: 36.0, resonant: 41.0}  # s, Table II
    yaw_interrupted_decay_time_s: 9.0   # s, Sec. VI ("about 9 s")
    x_multimode_floor_s: 20.0           # s, Sec. VI: x cannot get below ~20 s
# ---- generated below this line by: quad-design multimode --dof all --write (do not edit) ----
# gain: N/m (L, T, V) or N m/rad (R, P, Y); velocity: N s/m or N m s/rad. Roots in Hz or
# [Hz, Q]. metrics: design-time SISO values on the family plant (settling and decay in
# s, phase margin in deg, noise in m or rad /sqrt(Hz) at 10 Hz); scales = low-pass
# [pole-frequency, zero-frequency, pole-Q] factors on the paper's pattern.
generated_by: quad-design multimode --dof all --write
generated_utc: '2026-12-12'
designs:
  simple:
    L:
      gain: 15.388
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.0489, 3.0]
        - [9.3346, 3.0]
        - [9.3346, 3.0]
        - [9.3346, 3.0]
        poles:
        - [4.8696, 1.9125]
        - [5.6812, 2.8688]
        - [6.2493, 4.4626]
        - [6.6551, 5.7376]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.8116, 0.95251, 0.63751]
      metrics: {phase_margin_deg: 92.836, top_ugf_hz: 5.35981, gain_margin_db: 76.2575, noise_at_10hz: 8.93616e-21,
        noise_limit_at_10hz: 1.0e-20, max_real_pole: -1.44968e-05, stable: true, settling_time_s: 173.862,
        decay_time_s: 50.1334}
    T:
      gain: 21.874
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.2931, 3.0]
        - [8.555, 3.0]
        - [8.555, 3.0]
        poles:
        - [4.311, 1.6205]
        - [5.0295, 2.4307]
        - [5.5324, 3.7811]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.7185, 0.87296, 0.54016]
      metrics: {phase_margin_deg: 156.385, top_ugf_hz: 5.65636, gain_margin_db: 68.0089, noise_at_10hz: 1.32996e-19,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91646e-05, stable: true, settling_time_s: 199.879,
        decay_time_s: 65.8956}
    V:
      gain: 6.0286
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.3426, 3.0]
        - [9.6377, 3.0]
        - [9.6377, 3.0]
        - [9.6377, 3.0]
        poles:
        - [5.1753, 2.7799]
        - [6.0379, 4.1699]
        - [6.6416, 6.4865]
        - [7.0729, 8.3398]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.86255, 0.98344, 0.92665]
      metrics: {phase_margin_deg: 31.0382, top_ugf_hz: 4.59201, gain_margin_db: 1.55124, noise_at_10hz: 8.76035e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.76108e-05, stable: true, settling_time_s: 107.035,
        decay_time_s: 49.9502}
    R:
      gain: 0.012488
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [11.49, 3.0]
        - [11.853, 3.0]
        - [11.853, 3.0]
        poles:
        - [3.9383, 5.2142]
        - [4.5946, 7.8212]
        - [5.0541, 12.166]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.65638, 1.2095, 1.7381]
      metrics: {phase_margin_deg: 38.3561, top_ugf_hz: 5.48502, gain_margin_db: 12.7428, noise_at_10hz: 2.10533e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91645e-05, stable: true, settling_time_s: 153.69,
        decay_time_s: 144.319}
    P:
      gain: 0.27215
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.5661, 3.0]
        - [9.8682, 3.0]
        - [9.8682, 3.0]
        poles:
        - [6.3913, 1.4998]
        - [7.4565, 2.2497]
        - [8.2022, 3.4996]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0652, 1.007, 0.49994]
      metrics: {phase_margin_deg: 34.2187, top_ugf_hz: 4.64116, gain_margin_db: 1.49675, noise_at_10hz: 8.82441e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0200936, stable: true, settling_time_s: 27.2728,
        decay_time_s: 7.06734}
    Y:
      gain: 1.224
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.4961, 3.0]
        - [9.796, 3.0]
        - [9.796, 3.0]
        - [9.796, 3.0]
        - [9.796, 3.0]
        poles:
        - [6.2149, 1.1616]
        - [7.2507, 1.7424]
        - [7.9758, 2.7103]
        - [8.4937, 3.4847]
        - [8.908, 4.2591]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [1.0358, 0.99959, 0.38719]
      metrics: {phase_margin_deg: 30.073, top_ugf_hz: 4.05204, gain_margin_db: 2.82684, noise_at_10hz: 8.56587e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.146123, stable: true, settling_time_s: 22.649,
        decay_time_s: 6.84355}
  truncated:
    L:
      gain: 21.608
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.3315, 3.0]
        - [9.6262, 3.0]
        - [9.6262, 3.0]
        - [9.6262, 3.0]
        poles:
        - [5.2706, 3.1504]
        - [6.149, 4.7256]
        - [6.7639, 7.351]
        - [7.2031, 9.4513]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.87843, 0.98226, 1.0501]
      metrics: {phase_margin_deg: 81.8252, top_ugf_hz: 6.7037, gain_margin_db: 5.40647, noise_at_10hz: 8.73121e-21,
        noise_limit_at_10hz: 1.0e-20, max_real_pole: -1.3024e-05, stable: true, settling_time_s: 130.077,
        decay_time_s: 37.1807}
    T:
      gain: 35.945
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [6.7469, 3.0]
        - [6.96, 3.0]
        - [6.96, 3.0]
        poles:
        - [4.4261, 2.5841]
        - [5.1638, 3.8762]
        - [5.6801, 6.0296]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.73768, 0.7102, 0.86137]
      metrics: {phase_margin_deg: 148.458, top_ugf_hz: 5.66409, gain_margin_db: null, noise_at_10hz: 9.67997e-19,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91642e-05, stable: true, settling_time_s: 147.756,
        decay_time_s: 42.454}
    V:
      gain: 9.3745
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [10.542, 3.0]
        - [10.875, 3.0]
        - [10.875, 3.0]
        - [10.875, 3.0]
        poles:
        - [5.4224, 3.8415]
        - [6.3262, 5.7622]
        - [6.9588, 8.9634]
        - [7.4107, 11.524]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.90374, 1.1097, 1.2805]
      metrics: {phase_margin_deg: 35.9161, top_ugf_hz: 6.98499, gain_margin_db: 1.82761, noise_at_10hz: 6.95896e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.71717e-05, stable: true, settling_time_s: 69.069,
        decay_time_s: 33.8342}
    R:
      gain: 0.0065474
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.7363, 3.0]
        - [10.044, 3.0]
        - [10.044, 3.0]
        poles:
        - [5.926, 5.7165]
        - [6.9136, 8.5748]
        - [7.605, 13.339]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.98766, 1.0249, 1.9055]
      metrics: {phase_margin_deg: 30.3431, top_ugf_hz: 5.47378, gain_margin_db: 16.4108, noise_at_10hz: 8.93935e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91641e-05, stable: true, settling_time_s: .inf,
        decay_time_s: 113.78}
    P:
      gain: 0.27746
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.6004, 3.0]
        - [9.9035, 3.0]
        - [9.9035, 3.0]
        poles:
        - [6.6539, 3.9018]
        - [7.7629, 5.8527]
        - [8.5392, 9.1041]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.109, 1.0106, 1.3006]
      metrics: {phase_margin_deg: 107.396, top_ugf_hz: 7.41834, gain_margin_db: null, noise_at_10hz: 8.51381e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.02703, stable: true, settling_time_s: 28.4195,
        decay_time_s: 7.28059}
    Y:
      gain: 1.4885
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.1011, 3.0]
        - [9.3885, 3.0]
        - [9.3885, 3.0]
        poles:
        - [5.9316, 2.716]
        - [6.9202, 4.074]
        - [7.6123, 6.3374]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.98861, 0.95801, 0.90534]
      metrics: {phase_margin_deg: 81.8328, top_ugf_hz: 6.14287, gain_margin_db: null, noise_at_10hz: 8.6505e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.117965, stable: true, settling_time_s: 20.5223,
        decay_time_s: 6.15765}
  interrupted:
    L:
      gain: 0.21822
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.1008, 3.0]
        - [9.3882, 3.0]
        - [9.3882, 3.0]
        - [9.3882, 3.0]
        poles:
        - [5.1903, 4.0541]
        - [6.0554, 6.0811]
        - [6.6609, 9.4595]
        - [7.0935, 12.162]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.86506, 0.95798, 1.3514]
      metrics: {phase_margin_deg: null, top_ugf_hz: null, gain_margin_db: null, noise_at_10hz: 4.79097e-23,
        noise_limit_at_10hz: 1.0e-20, max_real_pole: -2.34779e-06, stable: true, settling_time_s: 199.989,
        decay_time_s: 4416.12}
    T:
      gain: 0.042717
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.274, 3.0]
        - [9.5669, 3.0]
        - [9.5669, 3.0]
        poles:
        - [4.2348, 2.8899]
        - [4.9406, 4.3348]
        - [5.4346, 6.7431]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.70579, 0.97621, 0.96329]
      metrics: {phase_margin_deg: null, top_ugf_hz: null, gain_margin_db: null, noise_at_10hz: 1.15907e-23,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: 3.2649e-08, stable: false, settling_time_s: .inf,
        decay_time_s: .inf}
    V:
      gain: 5.5079
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.7208, 3.0]
        - [10.028, 3.0]
        - [10.028, 3.0]
        poles:
        - [5.8113, 2.4647]
        - [6.7799, 3.697]
        - [7.4579, 5.7509]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.96856, 1.0232, 0.82155]
      metrics: {phase_margin_deg: 37.1595, top_ugf_hz: 4.24822, gain_margin_db: 12.7472, noise_at_10hz: 8.87601e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.77078e-05, stable: true, settling_time_s: .inf,
        decay_time_s: 88.8401}
    R:
      gain: 0.18143
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [10.296, 3.0]
        - [10.621, 3.0]
        - [10.621, 3.0]
        poles:
        - [4.4729, 2.9016]
        - [5.2184, 4.3525]
        - [5.7402, 6.7705]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.74548, 1.0838, 0.96721]
      metrics: {phase_margin_deg: 62.4302, top_ugf_hz: 5.74973, gain_margin_db: 18.641, noise_at_10hz: 7.79216e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91644e-05, stable: true, settling_time_s: 199.938,
        decay_time_s: 106.219}
    P:
      gain: 0.37265
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [7.8358, 3.0]
        - [8.0832, 3.0]
        - [8.0832, 3.0]
        poles:
        - [5.7972, 4.8879]
        - [6.7634, 7.3318]
        - [7.4398, 11.405]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.96621, 0.82482, 1.6293]
      metrics: {phase_margin_deg: 45.234, top_ugf_hz: 3.35765, gain_margin_db: 0.403386, noise_at_10hz: 8.71831e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.000367751, stable: true, settling_time_s: 31.2134,
        decay_time_s: 7.94301}
    Y:
      gain: 1.6619
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.5, 3.0]
        - [9.8, 3.0]
        - [9.8, 3.0]
        poles:
        - [6.0, 3.0]
        - [7.0, 4.5]
        - [7.7, 7.0]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0, 1.0, 1.0]
      metrics: {phase_margin_deg: 29.0698, top_ugf_hz: 3.38543, gain_margin_db: 4.92147, noise_at_10hz: 3.90629e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.11471, stable: true, settling_time_s: 29.4864,
        decay_time_s: 8.71761}
  resonant:
    L:
      gain: 4.4774
      modules:
      - name: resonant
        zeros:
        - [0.2, 0.5]
        poles:
        - [1.5, 0.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.6779, 3.0]
        - [9.9835, 3.0]
        - [9.9835, 3.0]
        poles:
        - [6.2452, 1.2703]
        - [7.2861, 1.9055]
        - [8.0147, 2.9641]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0409, 1.0187, 0.42345]
      metrics: {phase_margin_deg: 44.5914, top_ugf_hz: 3.40985, gain_margin_db: 15.9091, noise_at_10hz: 8.88703e-21,
        noise_limit_at_10hz: 1.0e-20, max_real_pole: -9.60565e-06, stable: true, settling_time_s: .inf,
        decay_time_s: 349.614}
    T:
      gain: 40.366
      modules:
      - name: resonant
        zeros:
        - [0.2, 0.5]
        poles:
        - [1.5, 0.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [7.4043, 3.0]
        - [7.6381, 3.0]
        - [7.6381, 3.0]
        poles:
        - [4.4816, 2.6484]
        - [5.2285, 3.9726]
        - [5.7514, 6.1797]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.74693, 0.7794, 0.88281]
      metrics: {phase_margin_deg: 123.867, top_ugf_hz: 5.71412, gain_margin_db: null, noise_at_10hz: 3.07995e-19,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91644e-05, stable: true, settling_time_s: 199.438,
        decay_time_s: 83.3472}
    V:
      gain: 8.5213
      modules:
      - name: resonant
        zeros:
        - [0.2, 0.5]
        poles:
        - [1.5, 0.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.9442, 3.0]
        - [10.258, 3.0]
        - [10.258, 3.0]
        - [10.258, 3.0]
        poles:
        - [5.723, 8.1792]
        - [6.6768, 12.269]
        - [7.3445, 19.085]
        - [7.8214, 24.538]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.95383, 1.0468, 2.7264]
      metrics: {phase_margin_deg: 45.6063, top_ugf_hz: 7.37458, gain_margin_db: 2.0901, noise_at_10hz: 9.14044e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.68442e-05, stable: true, settling_time_s: 137.244,
        decay_time_s: 59.1776}
    R:
      gain: 0.0063012
      modules:
      - name: resonant
        zeros:
        - [0.2, 0.5]
        poles:
        - [1.5, 0.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [10.249, 3.0]
        - [10.573, 3.0]
        - [10.573, 3.0]
        poles:
        - [5.789, 3.5846]
        - [6.7538, 5.3768]
        - [7.4292, 8.364]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.96483, 1.0788, 1.1949]
      metrics: {phase_margin_deg: null, top_ugf_hz: null, gain_margin_db: null, noise_at_10hz: 4.13283e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91644e-05, stable: true, settling_time_s: 199.961,
        decay_time_s: 129.14}
    P:
      gain: 0.44006
      modules:
      - name: resonant
        zeros:
        - [0.2, 0.5]
        poles:
        - [1.5, 0.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.2352, 3.0]
        - [9.5269, 3.0]
        - [9.5269, 3.0]
        poles:
        - [6.5477, 2.9195]
        - [7.6389, 4.3793]
        - [8.4028, 6.8122]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0913, 0.97213, 0.97317]
      metrics: {phase_margin_deg: 30.6218, top_ugf_hz: 4.08676, gain_margin_db: 1.503, noise_at_10hz: 8.74572e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.00300234, stable: true, settling_time_s: 31.0061,
        decay_time_s: 8.68301}
    Y:
      gain: 2.218
      modules:
      - name: resonant
        zeros:
        - [0.2, 0.5]
        poles:
        - [1.5, 0.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.5201, 3.0]
        - [9.8208, 3.0]
        - [9.8208, 3.0]
        poles:
        - [6.1145, 2.5488]
        - [7.1335, 3.8232]
        - [7.8469, 5.9471]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0191, 1.0021, 0.84959]
      metrics: {phase_margin_deg: 55.5795, top_ugf_hz: 5.94778, gain_margin_db: null, noise_at_10hz: 8.53189e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.127996, stable: true, settling_time_s: 18.7218,
        decay_time_s: 5.7598}
  velocity:
    L:
      gain: 798.01
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 22.5021, decay_time_s: 5.18674}
    T:
      gain: 676.92
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 42.1305, decay_time_s: 38.4948}
    V:
      gain: 877.03
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 10.5012, decay_time_s: 1.57953}
    R:
      gain: 19.246
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 10.6629, decay_time_s: 2.5536}
    P:
      gain: 1.1048
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 24.1998, decay_time_s: 6.2486}
    Y:
      gain: 12.588
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 11.543, decay_time_s: 3.87375}
