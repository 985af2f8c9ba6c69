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
    start_pole_scales: [0.6, 0.8, 0.9, 1.0]  # pole-frequency scales tried in that scan (dimensionless)
    starts: 2                     # count, Nelder-Mead runs from the best scan points (distinct scales)
    rescue:                       # designs that do not settle within t_end get a wider scan
      pole_scales: [0.4, 0.6, 0.8, 1.0, 1.3, 1.7]   # dimensionless (x the paper pattern)
      zero_scales: [0.8, 1.0, 1.3]                  # dimensionless
      q_scales: [0.5, 1.0, 2.0]                     # dimensionless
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
      gain: 20.078
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.2954, 3.0]
        - [9.5889, 3.0]
        - [9.5889, 3.0]
        - [9.5889, 3.0]
        - [9.5889, 3.0]
        poles:
        - [5.159, 1.5994]
        - [6.0188, 2.3992]
        - [6.6207, 3.732]
        - [7.0506, 4.7983]
        - [7.3945, 5.8646]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.85983, 0.97846, 0.53314]
      metrics: {phase_margin_deg: 167.171, top_ugf_hz: 6.22703, gain_margin_db: 14.0367, noise_at_10hz: 6.68282e-21,
        noise_limit_at_10hz: 1.0e-20, max_real_pole: -1.48441e-05, stable: true, settling_time_s: 131.435,
        decay_time_s: 38.7511}
    T:
      gain: 202.37
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.9386, 3.0]
        - [10.252, 3.0]
        - [10.252, 3.0]
        poles:
        - [14.588, 0.6]
        - [17.02, 0.9]
        - [18.722, 1.4]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [2.4314, 1.0462, 0.2]
      metrics: {phase_margin_deg: 77.2229, top_ugf_hz: 62.0807, gain_margin_db: null, noise_at_10hz: 8.71126e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91365e-05, stable: true, settling_time_s: 46.0641,
        decay_time_s: 44.4578}
    V:
      gain: 10.187
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.9383, 3.0]
        - [10.252, 3.0]
        - [10.252, 3.0]
        - [10.252, 3.0]
        - [10.252, 3.0]
        poles:
        - [5.4439, 1.9375]
        - [6.3513, 2.9063]
        - [6.9864, 4.5209]
        - [7.44, 5.8126]
        - [7.803, 7.1042]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.90732, 1.0461, 0.64584]
      metrics: {phase_margin_deg: 177.339, top_ugf_hz: 6.69288, gain_margin_db: 9.74638, noise_at_10hz: 9.02684e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.65495e-05, stable: true, settling_time_s: 65.4485,
        decay_time_s: 29.7486}
    R:
      gain: 0.020376
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [14.235, 3.0]
        - [14.684, 3.0]
        - [14.684, 3.0]
        poles:
        - [2.7268, 5.1331]
        - [3.1812, 7.6996]
        - [3.4994, 11.977]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.45446, 1.4984, 1.711]
      metrics: {phase_margin_deg: null, top_ugf_hz: null, gain_margin_db: null, noise_at_10hz: 7.97503e-19,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91365e-05, stable: true, settling_time_s: 7.13076,
        decay_time_s: 1.56417}
    P:
      gain: 0.28623
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.7859, 3.0]
        - [10.095, 3.0]
        - [10.095, 3.0]
        poles:
        - [6.4863, 1.3548]
        - [7.5673, 2.0322]
        - [8.324, 3.1613]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.081, 1.0301, 0.45161]
      metrics: {phase_margin_deg: 31.5023, top_ugf_hz: 4.54085, gain_margin_db: 1.98113, noise_at_10hz: 8.66748e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0259535, stable: true, settling_time_s: 27.3247,
        decay_time_s: 6.85104}
    Y:
      gain: 1.2061
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.7456, 3.0]
        - [10.053, 3.0]
        - [10.053, 3.0]
        - [10.053, 3.0]
        poles:
        - [6.275, 1.1574]
        - [7.3208, 1.7361]
        - [8.0529, 2.7006]
        - [8.5758, 3.4722]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [1.0458, 1.0258, 0.3858]
      metrics: {phase_margin_deg: 30.3023, top_ugf_hz: 3.96531, gain_margin_db: 3.2432, noise_at_10hz: 8.78757e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.143743, stable: true, settling_time_s: 22.9315,
        decay_time_s: 6.95686}
  truncated:
    L:
      gain: 30.52
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.7677, 3.0]
        - [10.076, 3.0]
        - [10.076, 3.0]
        - [10.076, 3.0]
        - [10.076, 3.0]
        poles:
        - [5.5568, 2.0524]
        - [6.483, 3.0786]
        - [7.1313, 4.789]
        - [7.5943, 6.1573]
        - [7.9648, 7.5256]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.92614, 1.0282, 0.68414]
      metrics: {phase_margin_deg: 102.178, top_ugf_hz: 6.97464, gain_margin_db: 5.0432, noise_at_10hz: 9.13897e-21,
        noise_limit_at_10hz: 1.0e-20, max_real_pole: -1.25827e-05, stable: true, settling_time_s: 94.2445,
        decay_time_s: 26.9483}
    T:
      gain: 162.2
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.5274, 3.0]
        - [9.8282, 3.0]
        - [9.8282, 3.0]
        poles:
        - [13.457, 1.5147]
        - [15.7, 2.272]
        - [17.27, 3.5342]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [2.2429, 1.0029, 0.50489]
      metrics: {phase_margin_deg: 32.0662, top_ugf_hz: 23.3911, gain_margin_db: 8.45314, noise_at_10hz: 8.54415e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.90887e-05, stable: true, settling_time_s: 52.7142,
        decay_time_s: 50.8623}
    V:
      gain: 10.878
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.5887, 3.0]
        - [9.8915, 3.0]
        - [9.8915, 3.0]
        - [9.8915, 3.0]
        - [9.8915, 3.0]
        poles:
        - [5.4619, 2.8953]
        - [6.3722, 4.343]
        - [7.0095, 6.7557]
        - [7.4646, 8.6859]
        - [7.8288, 10.616]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.91032, 1.0093, 0.9651]
      metrics: {phase_margin_deg: 85.9566, top_ugf_hz: 6.95614, gain_margin_db: 3.23005, noise_at_10hz: 4.63542e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.73453e-05, stable: true, settling_time_s: 65.6936,
        decay_time_s: 29.2265}
    R:
      gain: 0.00041976
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [13.96, 3.0]
        - [14.401, 3.0]
        - [14.401, 3.0]
        - [14.401, 3.0]
        - [14.401, 3.0]
        poles:
        - [3.374, 5.9311]
        - [3.9363, 8.8967]
        - [4.3299, 13.839]
        - [4.6111, 17.793]
        - [4.836, 21.747]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.56233, 1.4695, 1.977]
      metrics: {phase_margin_deg: null, top_ugf_hz: null, gain_margin_db: null, noise_at_10hz: 5.70429e-22,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.90887e-05, stable: true, settling_time_s: 3.9062,
        decay_time_s: 2.2534}
    P:
      gain: 0.27977
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.0661, 3.0]
        - [9.3524, 3.0]
        - [9.3524, 3.0]
        poles:
        - [6.441, 3.8]
        - [7.5145, 5.7]
        - [8.2659, 8.8667]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0735, 0.95433, 1.2667]
      metrics: {phase_margin_deg: 79.1594, top_ugf_hz: 6.93885, gain_margin_db: null, noise_at_10hz: 8.38785e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0353267, stable: true, settling_time_s: 27.602,
        decay_time_s: 7.23296}
    Y:
      gain: 1.5799
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.5825, 3.0]
        - [9.8851, 3.0]
        - [9.8851, 3.0]
        poles:
        - [6.1262, 2.6725]
        - [7.1472, 4.0087]
        - [7.8619, 6.2358]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.021, 1.0087, 0.89083]
      metrics: {phase_margin_deg: 96.5633, top_ugf_hz: 6.46746, gain_margin_db: null, noise_at_10hz: 8.86177e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0941606, stable: true, settling_time_s: 19.7695,
        decay_time_s: 5.88268}
  interrupted:
    L:
      gain: 55.648
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.7076, 3.0]
        - [10.014, 3.0]
        - [10.014, 3.0]
        - [10.014, 3.0]
        poles:
        - [5.3145, 2.6485]
        - [6.2003, 3.9727]
        - [6.8203, 6.1797]
        - [7.2632, 7.9454]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.88575, 1.0219, 0.88282]
      metrics: {phase_margin_deg: 92.1193, top_ugf_hz: 6.71342, gain_margin_db: 6.23622, noise_at_10hz: 8.84158e-21,
        noise_limit_at_10hz: 1.0e-20, max_real_pole: -1.1999e-05, stable: true, settling_time_s: 75.8926,
        decay_time_s: 20.6321}
    T:
      gain: 221.75
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.6856, 3.0]
        - [9.9915, 3.0]
        - [9.9915, 3.0]
        - [9.9915, 3.0]
        poles:
        - [11.345, 2.1167]
        - [13.235, 3.1751]
        - [14.559, 4.9391]
        - [15.504, 6.3502]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [1.8908, 1.0195, 0.70558]
      metrics: {phase_margin_deg: 30.5256, top_ugf_hz: 20.9522, gain_margin_db: null, noise_at_10hz: 7.11886e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.84211e-05, stable: true, settling_time_s: 67.4314,
        decay_time_s: 73.7909}
    V:
      gain: 6.8856
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.9961, 3.0]
        - [10.312, 3.0]
        - [10.312, 3.0]
        - [10.312, 3.0]
        - [10.312, 3.0]
        poles:
        - [5.1347, 3.5219]
        - [5.9905, 5.2829]
        - [6.5896, 8.2178]
        - [7.0175, 10.566]
        - [7.3598, 12.914]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.85579, 1.0522, 1.174]
      metrics: {phase_margin_deg: 30.0828, top_ugf_hz: 6.67111, gain_margin_db: 0.827418, noise_at_10hz: 4.00606e-19,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.75572e-05, stable: true, settling_time_s: 150.605,
        decay_time_s: 67.6793}
    R:
      gain: 0.00038898
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [16.677, 3.0]
        - [17.204, 3.0]
        - [17.204, 3.0]
        - [17.204, 3.0]
        - [17.204, 3.0]
        poles:
        - [2.5792, 2.6363]
        - [3.0091, 3.9544]
        - [3.31, 6.1513]
        - [3.525, 7.9088]
        - [3.6969, 9.6663]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.42987, 1.7555, 0.87875]
      metrics: {phase_margin_deg: null, top_ugf_hz: null, gain_margin_db: null, noise_at_10hz: 3.03639e-23,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.84211e-05, stable: true, settling_time_s: 5.12207,
        decay_time_s: 1.55056}
    P:
      gain: 0.38665
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.7331, 3.0]
        - [10.04, 3.0]
        - [10.04, 3.0]
        poles:
        - [6.831, 5.5443]
        - [7.9695, 8.3164]
        - [8.7665, 12.937]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.1385, 1.0245, 1.8481]
      metrics: {phase_margin_deg: 65.4054, top_ugf_hz: 7.28478, gain_margin_db: null, noise_at_10hz: 8.97344e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0485505, stable: true, settling_time_s: 31.128,
        decay_time_s: 7.82242}
    Y:
      gain: 2.879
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
      metrics: {phase_margin_deg: 126.283, top_ugf_hz: 6.71743, gain_margin_db: null, noise_at_10hz: 6.76141e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.123036, stable: true, settling_time_s: 22.5604,
        decay_time_s: 6.30557}
  resonant:
    L:
      gain: 41.18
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
        - [9.6077, 3.0]
        - [9.9111, 3.0]
        - [9.9111, 3.0]
        - [9.9111, 3.0]
        - [9.9111, 3.0]
        poles:
        - [5.5343, 2.0787]
        - [6.4567, 3.1181]
        - [7.1024, 4.8504]
        - [7.5636, 6.2362]
        - [7.9325, 7.622]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.92238, 1.0113, 0.69291]
      metrics: {phase_margin_deg: 140.943, top_ugf_hz: 6.75811, gain_margin_db: 6.60175, noise_at_10hz: 8.73468e-21,
        noise_limit_at_10hz: 1.0e-20, max_real_pole: -1.29139e-05, stable: true, settling_time_s: 115.315,
        decay_time_s: 37.593}
    T:
      gain: 330.8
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
        - [9.3923, 3.0]
        - [9.6889, 3.0]
        - [9.6889, 3.0]
        poles:
        - [16.431, 1.324]
        - [19.169, 1.986]
        - [21.086, 3.0894]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [2.7385, 0.98867, 0.44134]
      metrics: {phase_margin_deg: 36.5798, top_ugf_hz: 42.6713, gain_margin_db: null, noise_at_10hz: 8.36047e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91568e-05, stable: true, settling_time_s: 38.3266,
        decay_time_s: 33.1425}
    V:
      gain: 0.39986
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
        - [10.538, 3.0]
        - [10.87, 3.0]
        - [10.87, 3.0]
        - [10.87, 3.0]
        poles:
        - [3.5486, 4.3296]
        - [4.1401, 6.4943]
        - [4.5541, 10.102]
        - [4.8498, 12.989]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.59144, 1.1092, 1.4432]
      metrics: {phase_margin_deg: 30.6801, top_ugf_hz: 4.50972, gain_margin_db: 2.24237, noise_at_10hz: 1.6091e-21,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.75269e-05, stable: true, settling_time_s: 81.2066,
        decay_time_s: 28.9237}
    R:
      gain: 0.042794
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
        - [14.431, 3.0]
        - [14.886, 3.0]
        - [14.886, 3.0]
        poles:
        - [2.8199, 5.9214]
        - [3.2898, 8.8821]
        - [3.6188, 13.817]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.46998, 1.519, 1.9738]
      metrics: {phase_margin_deg: 87.1298, top_ugf_hz: 2.5114, gain_margin_db: 8.1871, noise_at_10hz: 5.02829e-19,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91568e-05, stable: true, settling_time_s: 9.45058,
        decay_time_s: 2.19488}
    P:
      gain: 0.42985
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
        - [8.6328, 3.0]
        - [8.9055, 3.0]
        - [8.9055, 3.0]
        poles:
        - [6.1948, 3.1749]
        - [7.2272, 4.7624]
        - [7.95, 7.4081]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0325, 0.90872, 1.0583]
      metrics: {phase_margin_deg: 38.512, top_ugf_hz: 6.15833, gain_margin_db: null, noise_at_10hz: 8.8586e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0267402, stable: true, settling_time_s: 31.1348,
        decay_time_s: 8.86241}
    Y:
      gain: 2.104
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
        - [9.8314, 3.0]
        - [10.142, 3.0]
        - [10.142, 3.0]
        poles:
        - [6.2159, 2.8751]
        - [7.2519, 4.3126]
        - [7.9771, 6.7086]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.036, 1.0349, 0.95837]
      metrics: {phase_margin_deg: 110.659, top_ugf_hz: 6.76733, gain_margin_db: null, noise_at_10hz: 8.89711e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.124252, stable: true, settling_time_s: 19.631,
        decay_time_s: 6.07711}
  velocity:
    L:
      gain: 794.33
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 22.5021, decay_time_s: 5.19572}
    T:
      gain: 678.03
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 42.1305, decay_time_s: 38.4876}
    V:
      gain: 878.52
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 10.5013, decay_time_s: 1.57779}
    R:
      gain: 19.11
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 10.6638, decay_time_s: 2.56887}
    P:
      gain: 1.106
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 24.1998, decay_time_s: 6.24301}
    Y:
      gain: 12.589
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 11.543, decay_time_s: 3.87403}
