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
      gain: 21.596
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.6646, 3.0]
        - [9.9698, 3.0]
        - [9.9698, 3.0]
        - [9.9698, 3.0]
        - [9.9698, 3.0]
        poles:
        - [5.3331, 1.563]
        - [6.222, 2.3445]
        - [6.8442, 3.6469]
        - [7.2886, 4.6889]
        - [7.6441, 5.7309]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.88885, 1.0173, 0.52099]
      metrics: {phase_margin_deg: 171.395, top_ugf_hz: 6.38385, gain_margin_db: 12.3693, noise_at_10hz: 8.45126e-21,
        noise_limit_at_10hz: 1.0e-20, max_real_pole: -1.4538e-05, stable: true, settling_time_s: 122.237,
        decay_time_s: 36.2405}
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
      gain: 9.4906
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.5884, 3.0]
        - [9.8912, 3.0]
        - [9.8912, 3.0]
        - [9.8912, 3.0]
        - [9.8912, 3.0]
        poles:
        - [5.3841, 2.0961]
        - [6.2814, 3.1442]
        - [6.9095, 4.8909]
        - [7.3582, 6.2883]
        - [7.7172, 7.6857]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.89734, 1.0093, 0.6987]
      metrics: {phase_margin_deg: 164.989, top_ugf_hz: 6.68729, gain_margin_db: 9.59144, noise_at_10hz: 8.46498e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.70132e-05, stable: true, settling_time_s: 68.4066,
        decay_time_s: 31.9328}
    R:
      gain: 1.1079e-05
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [15.087, 3.0]
        - [15.563, 3.0]
        - [15.563, 3.0]
        - [15.563, 3.0]
        - [15.563, 3.0]
        poles:
        - [5.2621, 12.0]
        - [6.1391, 18.0]
        - [6.753, 28.0]
        - [7.1915, 36.0]
        - [7.5423, 44.0]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.87701, 1.5881, 4.0]
      metrics: {phase_margin_deg: null, top_ugf_hz: null, gain_margin_db: null, noise_at_10hz: 4.56955e-20,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91484e-05, stable: true, settling_time_s: 5.67845,
        decay_time_s: 2.8702}
    P:
      gain: 0.28203
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.4158, 3.0]
        - [9.7132, 3.0]
        - [9.7132, 3.0]
        poles:
        - [6.4819, 1.2158]
        - [7.5623, 1.8236]
        - [8.3185, 2.8368]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0803, 0.99114, 0.40525]
      metrics: {phase_margin_deg: 30.2101, top_ugf_hz: 4.12236, gain_margin_db: 3.1033, noise_at_10hz: 8.96873e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0278171, stable: true, settling_time_s: 27.4472,
        decay_time_s: 7.00554}
    Y:
      gain: 1.0686
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.6957, 3.0]
        - [10.002, 3.0]
        - [10.002, 3.0]
        poles:
        - [5.9435, 1.4568]
        - [6.9341, 2.1853]
        - [7.6276, 3.3993]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.99059, 1.0206, 0.48561]
      metrics: {phase_margin_deg: 30.432, top_ugf_hz: 4.04879, gain_margin_db: 2.02651, noise_at_10hz: 9.05467e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.130006, stable: true, settling_time_s: 25.0677,
        decay_time_s: 7.69194}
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
      gain: 30.351
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [7.0692, 3.0]
        - [7.2924, 3.0]
        - [7.2924, 3.0]
        poles:
        - [4.5036, 2.7024]
        - [5.2542, 4.0536]
        - [5.7796, 6.3056]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.7506, 0.74412, 0.9008]
      metrics: {phase_margin_deg: 134.645, top_ugf_hz: 5.69933, gain_margin_db: null, noise_at_10hz: 5.82112e-19,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91642e-05, stable: true, settling_time_s: 175.019,
        decay_time_s: 49.9937}
    V:
      gain: 7.966
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [6.9826, 3.0]
        - [7.2031, 3.0]
        - [7.2031, 3.0]
        poles:
        - [3.3278, 2.9598]
        - [3.8824, 4.4397]
        - [4.2706, 6.9063]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.55463, 0.73501, 0.98661]
      metrics: {phase_margin_deg: 37.727, top_ugf_hz: 4.41638, gain_margin_db: 17.5128, noise_at_10hz: 8.83755e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.75092e-05, stable: true, settling_time_s: 60.8768,
        decay_time_s: 39.0892}
    R:
      gain: 0.41117
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [10.356, 3.0]
        - [10.683, 3.0]
        - [10.683, 3.0]
        poles:
        - [3.9089, 0.71047]
        - [4.5603, 1.0657]
        - [5.0164, 1.6578]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.65148, 1.0901, 0.23682]
      metrics: {phase_margin_deg: 78.6421, top_ugf_hz: 5.44227, gain_margin_db: null, noise_at_10hz: 9.01968e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91642e-05, stable: true, settling_time_s: 85.6757,
        decay_time_s: 31.4705}
    P:
      gain: 0.26567
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.9989, 3.0]
        - [9.2831, 3.0]
        - [9.2831, 3.0]
        poles:
        - [6.4544, 4.2357]
        - [7.5301, 6.3535]
        - [8.2831, 9.8832]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0757, 0.94725, 1.4119]
      metrics: {phase_margin_deg: 94.0434, top_ugf_hz: 7.07144, gain_margin_db: null, noise_at_10hz: 9.02363e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0318982, stable: true, settling_time_s: 28.5148,
        decay_time_s: 7.53088}
    Y:
      gain: 1.5503
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.4723, 3.0]
        - [9.7715, 3.0]
        - [9.7715, 3.0]
        poles:
        - [6.0935, 2.743]
        - [7.1091, 4.1145]
        - [7.82, 6.4003]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0156, 0.99709, 0.91433]
      metrics: {phase_margin_deg: 107.481, top_ugf_hz: 6.47659, gain_margin_db: null, noise_at_10hz: 8.82463e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.153707, stable: true, settling_time_s: 20.1224,
        decay_time_s: 6.02296}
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
      gain: 42.907
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [7.4891, 3.0]
        - [7.7256, 3.0]
        - [7.7256, 3.0]
        poles:
        - [4.4734, 5.4156]
        - [5.219, 8.1235]
        - [5.7409, 12.636]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.74557, 0.78833, 1.8052]
      metrics: {phase_margin_deg: 46.9838, top_ugf_hz: 5.83678, gain_margin_db: null, noise_at_10hz: 2.09041e-19,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91643e-05, stable: true, settling_time_s: 175.486,
        decay_time_s: 47.3338}
    V:
      gain: 7.5966
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [7.7712, 3.0]
        - [8.0166, 3.0]
        - [8.0166, 3.0]
        - [8.0166, 3.0]
        - [8.0166, 3.0]
        poles:
        - [4.8753, 6.6252]
        - [5.6878, 9.9378]
        - [6.2566, 15.459]
        - [6.6629, 19.876]
        - [6.9879, 24.292]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.81255, 0.81803, 2.2084]
      metrics: {phase_margin_deg: 165.466, top_ugf_hz: 5.86668, gain_margin_db: 5.87101, noise_at_10hz: 8.97866e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.75519e-05, stable: true, settling_time_s: 131.836,
        decay_time_s: 59.6587}
    R:
      gain: 0.0010616
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.6822, 3.0]
        - [9.9879, 3.0]
        - [9.9879, 3.0]
        - [9.9879, 3.0]
        - [9.9879, 3.0]
        poles:
        - [3.6537, 5.9708]
        - [4.2627, 8.9563]
        - [4.6889, 13.932]
        - [4.9934, 17.913]
        - [5.237, 21.893]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.60895, 1.0192, 1.9903]
      metrics: {phase_margin_deg: 43.5824, top_ugf_hz: 5.25519, gain_margin_db: 62.7022, noise_at_10hz: 1.4739e-22,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91644e-05, stable: true, settling_time_s: 23.6662,
        decay_time_s: 7.94549}
    P:
      gain: 0.38487
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.831, 3.0]
        - [9.1099, 3.0]
        - [9.1099, 3.0]
        poles:
        - [6.4963, 5.9501]
        - [7.579, 8.9251]
        - [8.3369, 13.883]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0827, 0.92958, 1.9834]
      metrics: {phase_margin_deg: 46.9915, top_ugf_hz: 6.74739, gain_margin_db: null, noise_at_10hz: 9.00195e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0475566, stable: true, settling_time_s: 31.2084,
        decay_time_s: 7.87552}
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
      gain: 35.597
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
        - [9.5293, 3.0]
        - [9.8302, 3.0]
        - [9.8302, 3.0]
        - [9.8302, 3.0]
        poles:
        - [5.3196, 2.6353]
        - [6.2062, 3.953]
        - [6.8268, 6.1491]
        - [7.2701, 7.906]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.88659, 1.0031, 0.87845]
      metrics: {phase_margin_deg: 119.305, top_ugf_hz: 6.53517, gain_margin_db: 7.81653, noise_at_10hz: 9.02576e-21,
        noise_limit_at_10hz: 1.0e-20, max_real_pole: -1.2671e-05, stable: true, settling_time_s: 133.644,
        decay_time_s: 43.5109}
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
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91324e-05, stable: true, settling_time_s: 38.4713,
        decay_time_s: 34.8804}
    V:
      gain: 7.3119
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
        - [9.4042, 3.0]
        - [9.7012, 3.0]
        - [9.7012, 3.0]
        poles:
        - [3.4117, 2.7834]
        - [3.9803, 4.1751]
        - [4.3783, 6.4947]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.56861, 0.98992, 0.92781]
      metrics: {phase_margin_deg: 30.6876, top_ugf_hz: 4.48234, gain_margin_db: 8.66587, noise_at_10hz: 2.46189e-19,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.7528e-05, stable: true, settling_time_s: 84.034,
        decay_time_s: 64.3594}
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
      gain: 0.4246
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
        - [9.225, 3.0]
        - [9.5164, 3.0]
        - [9.5164, 3.0]
        poles:
        - [6.5014, 3.4099]
        - [7.585, 5.1148]
        - [8.3435, 7.9564]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0836, 0.97106, 1.1366]
      metrics: {phase_margin_deg: 71.2117, top_ugf_hz: 6.76781, gain_margin_db: null, noise_at_10hz: 8.18864e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.023108, stable: true, settling_time_s: 31.204,
        decay_time_s: 8.9866}
    Y:
      gain: 2.1924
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
        - [9.6269, 3.0]
        - [9.931, 3.0]
        - [9.931, 3.0]
        poles:
        - [6.1798, 2.6306]
        - [7.2098, 3.9459]
        - [7.9308, 6.1381]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.03, 1.0134, 0.87687]
      metrics: {phase_margin_deg: 70.3637, top_ugf_hz: 6.11796, gain_margin_db: null, noise_at_10hz: 9.07729e-18,
        noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.171192, stable: true, settling_time_s: 19.141,
        decay_time_s: 5.8414}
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
