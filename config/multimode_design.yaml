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
    modulus_margin: 0.5           # dimensionless, min |1 + L| over the band: 0.5 guarantees
                                  #   >= 29 deg phase and >= 6 dB gain margin at EVERY crossing
                                  #   (the paper's ~30 deg, applied to all crossings, not only
                                  #   the top one; design choice)
    mm_weight: 25.0               # penalty per (relative modulus-margin deficit)^2
    coupled_passes: 2             # count, passes over the coupled families L/P and T/R: 1 =
                                  #   partner closed by its velocity stand-in only, 2 = then
                                  #   re-optimised with the partner's multi-mode design closed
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
    x_multimode_floor_s: 20.0           # s, Sec. VI: the x "damping time could not be reduced
                                        #   below about 20 s"; compared with the 1/e time (it
                                        #   follows the yaw 1/e of ~9 s; interpretation)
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
      gain: 14.06
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.5728, 3.0]
        - [9.8751, 3.0]
        - [9.8751, 3.0]
        - [9.8751, 3.0]
        - [9.8751, 3.0]
        poles:
        - [5.4775, 1.4781]
        - [6.3904, 2.2171]
        - [7.0294, 3.4489]
        - [7.4859, 4.4343]
        - [7.851, 5.4197]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.91291, 1.0077, 0.4927]
      metrics: {phase_margin_deg: 33.6542, top_ugf_hz: 3.65848, gain_margin_db: 5.95585, modulus_margin: 0.493102,
        noise_at_10hz: 9.04479e-21, noise_limit_at_10hz: 1.0e-20, max_real_pole: -0.0182102, stable: true,
        settling_time_s: 175.975, decay_time_s: 54.9143}
    T:
      gain: 182.34
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [10.041, 3.0]
        - [10.358, 3.0]
        - [10.358, 3.0]
        - [10.358, 3.0]
        - [10.358, 3.0]
        poles:
        - [9.7131, 0.97959]
        - [11.332, 1.4694]
        - [12.465, 2.2857]
        - [13.275, 2.9388]
        - [13.922, 3.5918]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [1.6189, 1.0569, 0.32653]
      metrics: {phase_margin_deg: 57.5171, top_ugf_hz: 26.5721, gain_margin_db: 7.68217, modulus_margin: 0.510818,
        noise_at_10hz: 8.94454e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.8818e-05, stable: true,
        settling_time_s: 45.8815, decay_time_s: 41.7758}
    V:
      gain: 6.0062
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.8704, 3.0]
        - [10.182, 3.0]
        - [10.182, 3.0]
        - [10.182, 3.0]
        - [10.182, 3.0]
        poles:
        - [5.5855, 2.0523]
        - [6.5164, 3.0785]
        - [7.1681, 4.7888]
        - [7.6335, 6.157]
        - [8.0059, 7.5252]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.93092, 1.039, 0.68411]
      metrics: {phase_margin_deg: 34.1037, top_ugf_hz: 4.41942, gain_margin_db: 6.02052, modulus_margin: 0.501225,
        noise_at_10hz: 9.02465e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.64423e-05, stable: true,
        settling_time_s: 122.661, decay_time_s: 50.5075}
    R:
      gain: 0.012784
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [10.972, 3.0]
        - [11.319, 3.0]
        - [11.319, 3.0]
        poles:
        - [2.7899, 7.3839]
        - [3.2549, 11.076]
        - [3.5804, 17.229]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.46499, 1.155, 2.4613]
      metrics: {phase_margin_deg: null, top_ugf_hz: null, gain_margin_db: null, modulus_margin: 0.641538,
        noise_at_10hz: 1.44819e-19, noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.8818e-05, stable: true,
        settling_time_s: 7.66745, decay_time_s: 2.00718}
    P:
      gain: 0.22589
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.6808, 3.0]
        - [9.9865, 3.0]
        - [9.9865, 3.0]
        poles:
        - [6.9476, 1.0748]
        - [8.1056, 1.6121]
        - [8.9161, 2.5078]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.1579, 1.019, 0.35825]
      metrics: {phase_margin_deg: 40.256, top_ugf_hz: 3.57812, gain_margin_db: 7.43488, modulus_margin: 0.499353,
        noise_at_10hz: 9.00492e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0182555, stable: true,
        settling_time_s: 28.6063, decay_time_s: 8.3101}
    Y:
      gain: 0.84974
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.6752, 3.0]
        - [9.9808, 3.0]
        - [9.9808, 3.0]
        - [9.9808, 3.0]
        poles:
        - [6.3647, 1.256]
        - [7.4255, 1.884]
        - [8.168, 2.9307]
        - [8.6984, 3.7681]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [1.0608, 1.0184, 0.41868]
      metrics: {phase_margin_deg: 42.1518, top_ugf_hz: 3.52984, gain_margin_db: 6.18569, modulus_margin: 0.490072,
        noise_at_10hz: 8.98991e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.104673, stable: true,
        settling_time_s: 30.5805, decay_time_s: 9.55358}
  truncated:
    L:
      gain: 15.541
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.5562, 3.0]
        - [9.858, 3.0]
        - [9.858, 3.0]
        - [9.858, 3.0]
        - [9.858, 3.0]
        poles:
        - [5.6661, 2.8562]
        - [6.6104, 4.2843]
        - [7.2715, 6.6645]
        - [7.7437, 8.5686]
        - [8.1214, 10.473]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.94435, 1.0059, 0.95207]
      metrics: {phase_margin_deg: 30.2047, top_ugf_hz: 3.60864, gain_margin_db: 5.04598, modulus_margin: 0.484817,
        noise_at_10hz: 9.01768e-21, noise_limit_at_10hz: 1.0e-20, max_real_pole: -0.0195864, stable: true,
        settling_time_s: 163.694, decay_time_s: 51.0559}
    T:
      gain: 102.98
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.7141, 3.0]
        - [10.021, 3.0]
        - [10.021, 3.0]
        - [10.021, 3.0]
        poles:
        - [10.043, 1.6592]
        - [11.717, 2.4888]
        - [12.889, 3.8715]
        - [13.726, 4.9776]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [1.6738, 1.0225, 0.55307]
      metrics: {phase_margin_deg: 57.3919, top_ugf_hz: 14.7876, gain_margin_db: 8.21701, modulus_margin: 0.432269,
        noise_at_10hz: 8.49392e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91244e-05, stable: true,
        settling_time_s: 66.0184, decay_time_s: 59.534}
    V:
      gain: 6.9859
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.2791, 3.0]
        - [9.5721, 3.0]
        - [9.5721, 3.0]
        - [9.5721, 3.0]
        - [9.5721, 3.0]
        poles:
        - [5.6581, 3.9734]
        - [6.6012, 5.9602]
        - [7.2613, 9.2713]
        - [7.7328, 11.92]
        - [8.11, 14.569]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.94302, 0.97674, 1.3245]
      metrics: {phase_margin_deg: 31.0435, top_ugf_hz: 4.36994, gain_margin_db: 6.52932, modulus_margin: 0.503624,
        noise_at_10hz: 9.12478e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.69263e-05, stable: true,
        settling_time_s: 117.226, decay_time_s: 45.3471}
    R:
      gain: 0.0013817
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [19.704, 3.0]
        - [20.326, 3.0]
        - [20.326, 3.0]
        poles:
        - [2.4412, 6.0057]
        - [2.848, 9.0085]
        - [3.1328, 14.013]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.40686, 2.0741, 2.0019]
      metrics: {phase_margin_deg: null, top_ugf_hz: null, gain_margin_db: null, modulus_margin: 0.928921,
        noise_at_10hz: 2.08851e-20, noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91244e-05, stable: true,
        settling_time_s: 5.72656, decay_time_s: 1.36409}
    P:
      gain: 0.21923
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.3861, 3.0]
        - [9.6825, 3.0]
        - [9.6825, 3.0]
        poles:
        - [6.7844, 2.857]
        - [7.9152, 4.2855]
        - [8.7067, 6.6664]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.1307, 0.98801, 0.95234]
      metrics: {phase_margin_deg: 34.216, top_ugf_hz: 3.42171, gain_margin_db: 6.0103, modulus_margin: 0.49899,
        noise_at_10hz: 9.00311e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0196499, stable: true,
        settling_time_s: 29.7934, decay_time_s: 8.76965}
    Y:
      gain: 0.88815
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.2511, 3.0]
        - [9.5433, 3.0]
        - [9.5433, 3.0]
        poles:
        - [6.2757, 3.0626]
        - [7.3217, 4.5939]
        - [8.0538, 7.1461]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.046, 0.9738, 1.0209]
      metrics: {phase_margin_deg: 33.5795, top_ugf_hz: 3.39892, gain_margin_db: 5.97501, modulus_margin: 0.492157,
        noise_at_10hz: 8.83815e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.103643, stable: true,
        settling_time_s: 31.0405, decay_time_s: 9.64848}
  interrupted:
    L:
      gain: 28.198
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.1453, 3.0]
        - [9.4341, 3.0]
        - [9.4341, 3.0]
        - [9.4341, 3.0]
        - [9.4341, 3.0]
        poles:
        - [5.5432, 3.1189]
        - [6.4671, 4.6784]
        - [7.1138, 7.2775]
        - [7.5757, 9.3568]
        - [7.9453, 11.436]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.92387, 0.96266, 1.0396]
      metrics: {phase_margin_deg: 29.8208, top_ugf_hz: 3.57606, gain_margin_db: 6.46399, modulus_margin: 0.489838,
        noise_at_10hz: 8.87451e-21, noise_limit_at_10hz: 1.0e-20, max_real_pole: -0.0269573, stable: true,
        settling_time_s: 123.41, decay_time_s: 37.0957}
    T:
      gain: 408.98
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [10.226, 3.0]
        - [10.549, 3.0]
        - [10.549, 3.0]
        - [10.549, 3.0]
        - [10.549, 3.0]
        poles:
        - [9.7975, 1.4859]
        - [11.43, 2.2289]
        - [12.573, 3.4671]
        - [13.39, 4.4577]
        - [14.043, 5.4483]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [1.6329, 1.0764, 0.4953]
      metrics: {phase_margin_deg: 29.215, top_ugf_hz: 17.0223, gain_margin_db: 7.89576, modulus_margin: 0.377572,
        noise_at_10hz: 8.97366e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.90333e-05, stable: true,
        settling_time_s: 72.2634, decay_time_s: 74.649}
    V:
      gain: 11.246
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.6668, 3.0]
        - [9.972, 3.0]
        - [9.972, 3.0]
        - [9.972, 3.0]
        poles:
        - [5.7046, 5.7009]
        - [6.6554, 8.5513]
        - [7.3209, 13.302]
        - [7.7963, 17.103]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.95077, 1.0176, 1.9003]
      metrics: {phase_margin_deg: 33.9044, top_ugf_hz: 4.32885, gain_margin_db: 7.27346, modulus_margin: 0.52878,
        noise_at_10hz: 8.83552e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.70273e-05, stable: true,
        settling_time_s: 120.922, decay_time_s: 42.1205}
    R:
      gain: 0.024769
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.1871, 3.0]
        - [8.4457, 3.0]
        - [8.4457, 3.0]
        poles:
        - [2.648, 12.0]
        - [3.0893, 18.0]
        - [3.3983, 28.0]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.44133, 0.8618, 4.0]
      metrics: {phase_margin_deg: null, top_ugf_hz: null, gain_margin_db: null, modulus_margin: 0.659201,
        noise_at_10hz: 1.38206e-19, noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.90333e-05, stable: true,
        settling_time_s: 12.4566, decay_time_s: 2.60409}
    P:
      gain: 0.33686
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.0045, 3.0]
        - [9.2888, 3.0]
        - [9.2888, 3.0]
        poles:
        - [6.681, 4.0236]
        - [7.7945, 6.0354]
        - [8.574, 9.3884]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.1135, 0.94784, 1.3412]
      metrics: {phase_margin_deg: 36.823, top_ugf_hz: 3.24879, gain_margin_db: 6.40766, modulus_margin: 0.503442,
        noise_at_10hz: 8.99529e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0271472, stable: true,
        settling_time_s: 32.2166, decay_time_s: 8.44815}
    Y:
      gain: 1.0151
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
      metrics: {phase_margin_deg: 26.4336, top_ugf_hz: 3.18633, gain_margin_db: 9.43047, modulus_margin: 0.440079,
        noise_at_10hz: 2.38705e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0773523, stable: true,
        settling_time_s: 42.8911, decay_time_s: 12.9279}
  resonant:
    L:
      gain: 20.989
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
        - [9.5658, 3.0]
        - [9.8678, 3.0]
        - [9.8678, 3.0]
        - [9.8678, 3.0]
        - [9.8678, 3.0]
        poles:
        - [5.6844, 2.8633]
        - [6.6318, 4.295]
        - [7.295, 6.6811]
        - [7.7687, 8.59]
        - [8.1477, 10.499]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.9474, 1.0069, 0.95444]
      metrics: {phase_margin_deg: 30.8269, top_ugf_hz: 3.61693, gain_margin_db: 6.32197, modulus_margin: 0.494551,
        noise_at_10hz: 8.87649e-21, noise_limit_at_10hz: 1.0e-20, max_real_pole: -0.0135552, stable: true,
        settling_time_s: .inf, decay_time_s: 73.6906}
    T:
      gain: 200.54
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
        - [9.7971, 3.0]
        - [10.107, 3.0]
        - [10.107, 3.0]
        - [10.107, 3.0]
        - [10.107, 3.0]
        poles:
        - [9.2456, 1.4744]
        - [10.787, 2.2116]
        - [11.865, 3.4403]
        - [12.636, 4.4233]
        - [13.252, 5.4062]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [1.5409, 1.0313, 0.49147]
      metrics: {phase_margin_deg: 52.7327, top_ugf_hz: 14.8359, gain_margin_db: 12.0942, modulus_margin: 0.502654,
        noise_at_10hz: 8.78932e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91185e-05, stable: true,
        settling_time_s: 51.5091, decay_time_s: 37.1307}
    V:
      gain: 7.9888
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
        - [10.016, 3.0]
        - [10.332, 3.0]
        - [10.332, 3.0]
        - [10.332, 3.0]
        - [10.332, 3.0]
        poles:
        - [5.864, 3.9971]
        - [6.8413, 5.9956]
        - [7.5255, 9.3265]
        - [8.0141, 11.991]
        - [8.4051, 14.656]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.97733, 1.0543, 1.3324]
      metrics: {phase_margin_deg: 31.396, top_ugf_hz: 4.34171, gain_margin_db: 6.37025, modulus_margin: 0.515404,
        noise_at_10hz: 9.2642e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -2.69721e-05, stable: true,
        settling_time_s: 158.619, decay_time_s: 62.7493}
    R:
      gain: 0.00034202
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
        - [17.559, 3.0]
        - [18.113, 3.0]
        - [18.113, 3.0]
        - [18.113, 3.0]
        - [18.113, 3.0]
        poles:
        - [4.7744, 8.3836]
        - [5.5702, 12.575]
        - [6.1272, 19.562]
        - [6.525, 25.151]
        - [6.8433, 30.74]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.79574, 1.8483, 2.7945]
      metrics: {phase_margin_deg: null, top_ugf_hz: null, gain_margin_db: null, modulus_margin: 0.651859,
        noise_at_10hz: 1.23904e-19, noise_limit_at_10hz: 1.0e-17, max_real_pole: -3.91185e-05, stable: true,
        settling_time_s: 5.83767, decay_time_s: 2.46583}
    P:
      gain: 0.31455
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
        - [9.1478, 3.0]
        - [9.4367, 3.0]
        - [9.4367, 3.0]
        poles:
        - [6.6931, 2.8056]
        - [7.8086, 4.2084]
        - [8.5895, 6.5463]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.1155, 0.96293, 0.93519]
      metrics: {phase_margin_deg: 33.4078, top_ugf_hz: 3.50717, gain_margin_db: 5.84416, modulus_margin: 0.489833,
        noise_at_10hz: 9.00156e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.013555, stable: true,
        settling_time_s: 35.491, decay_time_s: 12.0393}
    Y:
      gain: 1.2639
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
        - [9.3008, 3.0]
        - [9.5945, 3.0]
        - [9.5945, 3.0]
        poles:
        - [6.3278, 3.0116]
        - [7.3824, 4.5174]
        - [8.1207, 7.027]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0546, 0.97903, 1.0039]
      metrics: {phase_margin_deg: 33.0163, top_ugf_hz: 3.4586, gain_margin_db: 5.99435, modulus_margin: 0.49614,
        noise_at_10hz: 9.1088e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.0969888, stable: true,
        settling_time_s: 31.2202, decay_time_s: 10.3105}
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
  interrupted_generic_lowpass:
    Y:
      gain: 1.7009
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.0405, 3.0]
        - [9.326, 3.0]
        - [9.326, 3.0]
        poles:
        - [6.1974, 3.3624]
        - [7.2303, 5.0435]
        - [7.9534, 7.8455]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0329, 0.95164, 1.1208]
      metrics: {phase_margin_deg: 30.3414, top_ugf_hz: 3.34836, gain_margin_db: 6.13903, modulus_margin: 0.492742,
        noise_at_10hz: 8.99813e-18, noise_limit_at_10hz: 1.0e-17, max_real_pole: -0.116048, stable: true,
        settling_time_s: 29.4499, decay_time_s: 8.6171}
