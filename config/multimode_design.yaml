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
    loop_delay_s: 0.0039          # s, one sample at 256 Hz (first-order Pade) in every design
                                  #   loop: the ZOH's half sample plus margin for the discrete
                                  #   filters, so designs stay stable when sampled (design choice)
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
      gain: 21.533
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.5021, 3.0]
        - [9.8021, 3.0]
        - [9.8021, 3.0]
        - [9.8021, 3.0]
        - [9.8021, 3.0]
        poles:
        - [5.2482, 1.5353]
        - [6.1229, 2.303]
        - [6.7352, 3.5824]
        - [7.1726, 4.606]
        - [7.5225, 5.6295]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.8747, 1.0002, 0.51177]
      metrics: {phase_margin_deg: 153.45, top_ugf_hz: 6.14461, gain_margin_db: 13.5608, noise_at_10hz: 7.27321e-21,
        noise_limit_at_10hz: 1.0e-20, max_real_pole: -1.43652e-05, stable: true, settling_time_s: 122.254,
        decay_time_s: 36.3646}
    T:
      gain: 172.75
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [10.372, 3.0]
        - [10.699, 3.0]
        - [10.699, 3.0]
        poles:
        - [14.593, 0.6]
        - [17.026, 0.9]
        - [18.728, 1.4]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [2.4322, 1.0918, 0.2]
      metrics: {phase_margin_deg: 31.2938, top_ugf_hz: 47.8367, gain_margin_db: 2.60653, noise_at_10hz: 7.68665e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91475e-05, stable: true, settling_time_s: 49.2002,
        decay_time_s: 45.6504}
    V:
      gain: 9.3147
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.3011, 3.0]
        - [9.5948, 3.0]
        - [9.5948, 3.0]
        - [9.5948, 3.0]
        - [9.5948, 3.0]
        poles:
        - [5.3127, 2.105]
        - [6.1982, 3.1575]
        - [6.818, 4.9117]
        - [7.2607, 6.315]
        - [7.6149, 7.7184]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.88545, 0.97906, 0.70167]
      metrics: {phase_margin_deg: 131.249, top_ugf_hz: 6.21645, gain_margin_db: 13.4918, noise_at_10hz: 9.00451e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.73287e-05, stable: true, settling_time_s: 69.5984,
        decay_time_s: 32.5231}
    R:
      gain: 1.3286e-06
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [27.893, 3.0]
        - [28.774, 3.0]
        - [28.774, 3.0]
        - [28.774, 3.0]
        - [28.774, 3.0]
        poles:
        - [5.6054, 12.0]
        - [6.5396, 18.0]
        - [7.1936, 28.0]
        - [7.6607, 36.0]
        - [8.0344, 44.0]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.93423, 2.9361, 4.0]
      metrics: {phase_margin_deg: null, top_ugf_hz: null, gain_margin_db: null, noise_at_10hz: 1.11949e-19,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91484e-05, stable: true, settling_time_s: 5.95573,
        decay_time_s: 2.87031}
    P:
      gain: 0.2661
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.4735, 3.0]
        - [9.7726, 3.0]
        - [9.7726, 3.0]
        poles:
        - [6.4835, 1.2781]
        - [7.5641, 1.9171]
        - [8.3205, 2.9822]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0806, 0.99721, 0.42602]
      metrics: {phase_margin_deg: 34.1185, top_ugf_hz: 4.07316, gain_margin_db: 3.30011, noise_at_10hz: 8.71261e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0277177, stable: true, settling_time_s: 27.438,
        decay_time_s: 7.28119}
    Y:
      gain: 1.0343
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.9091, 3.0]
        - [10.222, 3.0]
        - [10.222, 3.0]
        poles:
        - [5.9674, 1.585]
        - [6.962, 2.3775]
        - [7.6582, 3.6983]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.99457, 1.0431, 0.52833]
      metrics: {phase_margin_deg: 32.6021, top_ugf_hz: 4.14206, gain_margin_db: 1.38205, noise_at_10hz: 9.08966e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.126871, stable: true, settling_time_s: 25.5896,
        decay_time_s: 7.88203}
  truncated:
    L:
      gain: 25.807
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.5766, 3.0]
        - [9.8791, 3.0]
        - [9.8791, 3.0]
        - [9.8791, 3.0]
        poles:
        - [5.3047, 2.659]
        - [6.1888, 3.9886]
        - [6.8077, 6.2044]
        - [7.2497, 7.9771]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.88411, 1.0081, 0.88635]
      metrics: {phase_margin_deg: 92.5458, top_ugf_hz: 6.63392, gain_margin_db: 5.37895, noise_at_10hz: 8.87155e-21,
        noise_limit_at_10hz: 1.0e-20, max_real_pole: -1.24131e-05, stable: true, settling_time_s: 104.996,
        decay_time_s: 31.6021}
    T:
      gain: 168.77
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [10.945, 3.0]
        - [11.29, 3.0]
        - [11.29, 3.0]
        poles:
        - [14.815, 1.3716]
        - [17.285, 2.0574]
        - [19.013, 3.2004]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [2.4692, 1.1521, 0.45721]
      metrics: {phase_margin_deg: 33.7684, top_ugf_hz: 22.6387, gain_margin_db: 4.09452, noise_at_10hz: 7.54613e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91559e-05, stable: true, settling_time_s: 52.8237,
        decay_time_s: 52.1316}
    V:
      gain: 6.5279
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [6.9711, 3.0]
        - [7.1912, 3.0]
        - [7.1912, 3.0]
        poles:
        - [3.333, 2.9608]
        - [3.8885, 4.4412]
        - [4.2773, 6.9085]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.5555, 0.7338, 0.98693]
      metrics: {phase_margin_deg: 43.3988, top_ugf_hz: 4.39796, gain_margin_db: 19.0724, noise_at_10hz: 7.44963e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.75118e-05, stable: true, settling_time_s: 76.4038,
        decay_time_s: 47.6409}
    R:
      gain: 0.042464
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [11.873, 3.0]
        - [12.248, 3.0]
        - [12.248, 3.0]
        poles:
        - [2.6849, 5.0455]
        - [3.1324, 7.5682]
        - [3.4457, 11.773]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.44749, 1.2498, 1.6818]
      metrics: {phase_margin_deg: 56.6969, top_ugf_hz: 2.5261, gain_margin_db: 3.47309, noise_at_10hz: 1.9601e-19,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91559e-05, stable: true, settling_time_s: 9.8447,
        decay_time_s: 2.28242}
    P:
      gain: 0.27225
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.6167, 3.0]
        - [8.8888, 3.0]
        - [8.8888, 3.0]
        poles:
        - [6.2008, 3.4971]
        - [7.2343, 5.2457]
        - [7.9577, 8.16]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0335, 0.90702, 1.1657]
      metrics: {phase_margin_deg: 49.5061, top_ugf_hz: 6.2135, gain_margin_db: null, noise_at_10hz: 8.61077e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0318999, stable: true, settling_time_s: 28.603,
        decay_time_s: 7.42756}
    Y:
      gain: 1.5239
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.6098, 3.0]
        - [9.9132, 3.0]
        - [9.9132, 3.0]
        poles:
        - [6.0755, 2.6001]
        - [7.088, 3.9002]
        - [7.7968, 6.0669]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0126, 1.0116, 0.8667]
      metrics: {phase_margin_deg: 99.8876, top_ugf_hz: 6.32162, gain_margin_db: null, noise_at_10hz: 7.59731e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.132355, stable: true, settling_time_s: 20.4541,
        decay_time_s: 6.12411}
  interrupted:
    L:
      gain: 54.069
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.6837, 3.0]
        - [9.9895, 3.0]
        - [9.9895, 3.0]
        - [9.9895, 3.0]
        poles:
        - [5.3241, 2.8132]
        - [6.2114, 4.2198]
        - [6.8326, 6.5641]
        - [7.2763, 8.4395]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.88735, 1.0193, 0.93773]
      metrics: {phase_margin_deg: 67.8563, top_ugf_hz: 6.79933, gain_margin_db: 5.19463, noise_at_10hz: 9.02078e-21,
        noise_limit_at_10hz: 1.0e-20, max_real_pole: -1.17598e-05, stable: true, settling_time_s: 76.0734,
        decay_time_s: 21.2455}
    T:
      gain: 194.86
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [10.553, 3.0]
        - [10.886, 3.0]
        - [10.886, 3.0]
        - [10.886, 3.0]
        poles:
        - [10.823, 2.1651]
        - [12.627, 3.2476]
        - [13.89, 5.0518]
        - [14.792, 6.4952]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [1.8039, 1.1109, 0.72169]
      metrics: {phase_margin_deg: 34.8342, top_ugf_hz: 16.1882, gain_margin_db: 8.35659, noise_at_10hz: 8.56512e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91081e-05, stable: true, settling_time_s: 70.6945,
        decay_time_s: 77.8035}
    V:
      gain: 13.049
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [6.8958, 3.0]
        - [7.1136, 3.0]
        - [7.1136, 3.0]
        poles:
        - [3.3484, 3.401]
        - [3.9065, 5.1015]
        - [4.2972, 7.9357]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.55807, 0.72588, 1.1337]
      metrics: {phase_margin_deg: 33.9363, top_ugf_hz: 4.41663, gain_margin_db: 11.7756, noise_at_10hz: 8.44014e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.75097e-05, stable: true, settling_time_s: 70.8506,
        decay_time_s: 36.5848}
    R:
      gain: 0.0028995
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [12.272, 3.0]
        - [12.66, 3.0]
        - [12.66, 3.0]
        - [12.66, 3.0]
        poles:
        - [3.092, 7.7912]
        - [3.6073, 11.687]
        - [3.968, 18.179]
        - [4.2257, 23.374]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.51533, 1.2918, 2.5971]
      metrics: {phase_margin_deg: null, top_ugf_hz: null, gain_margin_db: null, noise_at_10hz: 2.06104e-21,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91081e-05, stable: true, settling_time_s: 5.92291,
        decay_time_s: 1.86445}
    P:
      gain: 0.3814
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.2869, 3.0]
        - [8.5486, 3.0]
        - [8.5486, 3.0]
        poles:
        - [6.129, 4.605]
        - [7.1505, 6.9075]
        - [7.8655, 10.745]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0215, 0.87231, 1.535]
      metrics: {phase_margin_deg: 39.1111, top_ugf_hz: 3.34077, gain_margin_db: 2.31774, noise_at_10hz: 8.56243e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0475556, stable: true, settling_time_s: 31.2296,
        decay_time_s: 7.93552}
    Y:
      gain: 1.2061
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
      metrics: {phase_margin_deg: 25.9124, top_ugf_hz: 3.23695, gain_margin_db: 7.93298, noise_at_10hz: 2.83582e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0889417, stable: true, settling_time_s: 37.5181,
        decay_time_s: 11.2433}
  resonant:
    L:
      gain: 35.684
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
        - [9.6414, 3.0]
        - [9.9459, 3.0]
        - [9.9459, 3.0]
        - [9.9459, 3.0]
        poles:
        - [5.342, 2.6899]
        - [6.2323, 4.0349]
        - [6.8555, 6.2765]
        - [7.3007, 8.0698]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.89033, 1.0149, 0.89664]
      metrics: {phase_margin_deg: 100.309, top_ugf_hz: 6.6587, gain_margin_db: 6.37021, noise_at_10hz: 8.90085e-21,
        noise_limit_at_10hz: 1.0e-20, max_real_pole: -1.27373e-05, stable: true, settling_time_s: 132.665,
        decay_time_s: 43.4037}
    T:
      gain: 351.56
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
        - [10.17, 3.0]
        - [10.491, 3.0]
        - [10.491, 3.0]
        poles:
        - [14.081, 1.2679]
        - [16.428, 1.9018]
        - [18.071, 2.9584]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [2.3469, 1.0705, 0.42263]
      metrics: {phase_margin_deg: 31.6147, top_ugf_hz: 25.2952, gain_margin_db: 6.13268, noise_at_10hz: 8.51677e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91308e-05, stable: true, settling_time_s: 38.4713,
        decay_time_s: 34.8804}
    V:
      gain: 7.0085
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
        - [9.2639, 3.0]
        - [9.5564, 3.0]
        - [9.5564, 3.0]
        poles:
        - [3.4277, 2.7132]
        - [3.999, 4.0698]
        - [4.3989, 6.3308]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.57128, 0.97515, 0.9044]
      metrics: {phase_margin_deg: 39.7356, top_ugf_hz: 4.47486, gain_margin_db: 8.90355, noise_at_10hz: 2.73634e-19,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.75282e-05, stable: true, settling_time_s: 86.628,
        decay_time_s: 67.2418}
    R:
      gain: 0.038456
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
        - [16.191, 3.0]
        - [16.702, 3.0]
        - [16.702, 3.0]
        poles:
        - [2.7811, 7.8522]
        - [3.2446, 11.778]
        - [3.5691, 18.322]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.46352, 1.7043, 2.6174]
      metrics: {phase_margin_deg: 62.5777, top_ugf_hz: 2.53245, gain_margin_db: 7.08622, noise_at_10hz: 6.07075e-19,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91308e-05, stable: true, settling_time_s: 8.35291,
        decay_time_s: 2.1517}
    P:
      gain: 0.42844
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
        - [9.338, 3.0]
        - [9.6329, 3.0]
        - [9.6329, 3.0]
        poles:
        - [6.5315, 3.4184]
        - [7.6201, 5.1276]
        - [8.3821, 7.9763]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0886, 0.98295, 1.1395]
      metrics: {phase_margin_deg: 82.5323, top_ugf_hz: 6.92607, gain_margin_db: null, noise_at_10hz: 7.96839e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0231657, stable: true, settling_time_s: 31.2038,
        decay_time_s: 8.90952}
    Y:
      gain: 2.1546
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
        - [9.6511, 3.0]
        - [9.9558, 3.0]
        - [9.9558, 3.0]
        poles:
        - [6.1524, 2.6645]
        - [7.1778, 3.9967]
        - [7.8956, 6.2171]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0254, 1.0159, 0.88815]
      metrics: {phase_margin_deg: 87.5013, top_ugf_hz: 6.3117, gain_margin_db: null, noise_at_10hz: 8.41356e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.168198, stable: true, settling_time_s: 19.3368,
        decay_time_s: 5.94537}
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
