# Multi-mode designs of small triple example (3 kg stages) (suspensions/small_triple/suspension.yaml), part of a design bundle (bundle.yaml).
# Design inputs: those of config/multimode_design.yaml (units and sources there),
# with this suspension's noise limits (targets.noise_limits, m or rad /sqrt(Hz)
# at 10 Hz on its lowest stage) and the loop delay of the bundle's rate
# (targets.loop_delay_s, s).
design_inputs:
  targets:
    phase_margin_deg: 30.0
    noise_frequency_hz: 10.0
    noise_limits: {L: 1.0e-16, T: 1.0e-15, V: 1.0e-15, R: 1.0e-14, P: 1.0e-14, Y: 1.0e-14}
    settle_level: 0.02
    loop_delay_s: 0.0039
    noise_margin: 0.9
  laws:
    simple:
      zeros: [0.04]
      poles: [40.0]
    truncated:
      zeros: [0.04]
      poles: [40.0, 3.5]
    interrupted:
      zeros: [0.04, 2.0]
      poles: [0.75, 4.5]
    resonant:
      zeros:
      - [0.2, 0.5]
      poles:
      - [1.5, 0.5]
  paper_lowpass:
    poles:
    - [6.0, 3.0]
    - [7.0, 4.5]
    - [7.7, 7.0]
    zeros:
    - [9.5, 3.0]
    - [9.8, 3.0]
    - [9.8, 3.0]
    extra_poles:
    - [8.2, 9.0]
    - [8.6, 11.0]
    extra_zeros:
    - [9.8, 3.0]
    - [9.8, 3.0]
  optimiser:
    stages: [3, 4, 5]
    max_evaluations: 80
    gain_scan_points: 12
    start_pole_scales: [0.6, 0.8, 0.9, 1.0]
    starts: 2
    rescue:
      pole_scales: [0.4, 0.6, 0.8, 1.0, 1.3, 1.7]
      zero_scales: [0.8, 1.0, 1.3]
      q_scales: [0.5, 1.0, 2.0]
    stage_gain: 0.05
    max_pole_hz: 40.0
    t_end_s: 200.0
    dt_s: 0.2
    pm_weight: 0.05
    modulus_margin: 0.5
    mm_weight: 25.0
    coupled_passes: 2
    noise_weight: 20.0
  velocity: {pole_hz: 50.0, sweep_min: 0.1, sweep_max: 100000.0, sweep_points: 49, refine_points: 41,
    t_end_s: 300.0, dt_s: 0.05}
  paper:
    velocity_settling_time_s: 18.0
    velocity_decay_time_s: 4.5
    velocity_damping_kg_per_s: 55.0
    yaw_settling_time_s: {simple: 43.0, truncated: 42.0, interrupted: 36.0, resonant: 41.0}
    yaw_interrupted_decay_time_s: 9.0
    x_multimode_floor_s: 20.0
# ---- generated below this line by: quad-design multimode --dof all --write (do not edit) ----
# gain: N/m (L, T, V) or N m/rad (R, P, Y); velocity: N s/m or N m s/rad. Roots in Hz or
# [Hz, Q]. metrics: design-time SISO values on the family plant (settling and decay in
# s, phase margin in deg, noise in m or rad /sqrt(Hz) at 10 Hz); scales = low-pass
# [pole-frequency, zero-frequency, pole-Q] factors on the paper's pattern.
generated_by: quad-design bundle --suspension suspensions/small_triple/suspension.yaml --rate 256
generated_utc: '2026-12-18'
designs:
  simple:
    L:
      gain: 21.39
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [10.887, 3.0]
        - [11.23, 3.0]
        - [11.23, 3.0]
        - [11.23, 3.0]
        poles:
        - [12.458, 0.6]
        - [14.535, 0.9]
        - [15.988, 1.4]
        - [17.027, 1.8]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [2.0764, 1.146, 0.2]
      metrics: {phase_margin_deg: 83.8603, top_ugf_hz: 33.8316, gain_margin_db: 6.60163, modulus_margin: 0.499552,
        noise_at_10hz: 8.74357e-17, noise_limit_at_10hz: 1.0e-16, max_real_pole: -0.159314, stable: true,
        settling_time_s: 13.6501, decay_time_s: 3.53872}
    T:
      gain: 16.508
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [11.483, 3.0]
        - [11.845, 3.0]
        - [11.845, 3.0]
        poles:
        - [13.784, 1.0568]
        - [16.081, 1.5852]
        - [17.689, 2.4659]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [2.2973, 1.2087, 0.35227]
      metrics: {phase_margin_deg: 91.4603, top_ugf_hz: 24.8477, gain_margin_db: 9.90982, modulus_margin: 0.624568,
        noise_at_10hz: 9.02552e-16, noise_limit_at_10hz: 1.0e-15, max_real_pole: -0.0014905, stable: true,
        settling_time_s: 16.6532, decay_time_s: 11.102}
    V:
      gain: 2.675
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.3943, 3.0]
        - [9.691, 3.0]
        - [9.691, 3.0]
        - [9.691, 3.0]
        - [9.691, 3.0]
        poles:
        - [5.9405, 1.4417]
        - [6.9306, 2.1625]
        - [7.6237, 3.3639]
        - [8.1187, 4.325]
        - [8.5147, 5.2861]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.99009, 0.98888, 0.48056]
      metrics: {phase_margin_deg: 36.9404, top_ugf_hz: 3.96623, gain_margin_db: 6.2949, modulus_margin: 0.493215,
        noise_at_10hz: 8.81125e-16, noise_limit_at_10hz: 1.0e-15, max_real_pole: -0.00121421, stable: true,
        settling_time_s: 9.59573, decay_time_s: 2.94086}
    R:
      gain: 2.1936e-05
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [28.5, 3.0]
        - [29.4, 3.0]
        - [29.4, 3.0]
        - [29.4, 3.0]
        poles:
        - [4.742, 9.0636]
        - [5.5323, 13.595]
        - [6.0855, 21.148]
        - [6.4807, 27.191]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.79033, 3.0, 3.0212]
      metrics: {phase_margin_deg: 39.2896, top_ugf_hz: 4.48337, gain_margin_db: 4.7324, modulus_margin: 0.497915,
        noise_at_10hz: 2.24979e-16, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.00149056, stable: true,
        settling_time_s: 11.3048, decay_time_s: 2.94409}
    P:
      gain: 0.0011598
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.3471, 3.0]
        - [9.6422, 3.0]
        - [9.6422, 3.0]
        - [9.6422, 3.0]
        poles:
        - [4.9075, 2.2432]
        - [5.7255, 3.3648]
        - [6.298, 5.2342]
        - [6.707, 6.7297]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.81792, 0.9839, 0.74774]
      metrics: {phase_margin_deg: 74.5892, top_ugf_hz: 6.50056, gain_margin_db: 14.4328, modulus_margin: 0.491669,
        noise_at_10hz: 7.17886e-16, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.158983, stable: true,
        settling_time_s: 8.68716, decay_time_s: 6.28999}
    Y:
      gain: 0.065432
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [10.174, 3.0]
        - [10.495, 3.0]
        - [10.495, 3.0]
        - [10.495, 3.0]
        - [10.495, 3.0]
        poles:
        - [9.8278, 1.0674]
        - [11.466, 1.6011]
        - [12.612, 2.4906]
        - [13.431, 3.2022]
        - [14.087, 3.9138]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [1.638, 1.0709, 0.3558]
      metrics: {phase_margin_deg: 57.8966, top_ugf_hz: 25.2023, gain_margin_db: 8.23338, modulus_margin: 0.533302,
        noise_at_10hz: 6.81927e-15, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.257407, stable: true,
        settling_time_s: 15.6028, decay_time_s: 3.8849}
  truncated:
    L:
      gain: 9.3362
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.3908, 3.0]
        - [9.6874, 3.0]
        - [9.6874, 3.0]
        poles:
        - [6.834, 2.8102]
        - [7.973, 4.2153]
        - [8.7703, 6.5572]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.139, 0.98851, 0.93674]
      metrics: {phase_margin_deg: 34.6974, top_ugf_hz: 3.37466, gain_margin_db: 5.93304, modulus_margin: 0.494856,
        noise_at_10hz: 9.0267e-17, noise_limit_at_10hz: 1.0e-16, max_real_pole: -0.186127, stable: true,
        settling_time_s: 19.4088, decay_time_s: 5.37267}
    T:
      gain: 12.149
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.0769, 3.0]
        - [8.332, 3.0]
        - [8.332, 3.0]
        poles:
        - [6.6325, 2.8088]
        - [7.738, 4.2131]
        - [8.5118, 6.5538]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.1054, 0.8502, 0.93625]
      metrics: {phase_margin_deg: 36.5305, top_ugf_hz: 3.56488, gain_margin_db: 6.80286, modulus_margin: 0.499207,
        noise_at_10hz: 8.99128e-16, noise_limit_at_10hz: 1.0e-15, max_real_pole: -0.00149049, stable: true,
        settling_time_s: 21.0528, decay_time_s: 11.251}
    V:
      gain: 2.8233
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.3825, 3.0]
        - [9.6788, 3.0]
        - [9.6788, 3.0]
        - [9.6788, 3.0]
        poles:
        - [6.0713, 3.2987]
        - [7.0832, 4.9481]
        - [7.7915, 7.697]
        - [8.2975, 9.8961]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [1.0119, 0.98763, 1.0996]
      metrics: {phase_margin_deg: 31.9029, top_ugf_hz: 3.85717, gain_margin_db: 6.27352, modulus_margin: 0.502531,
        noise_at_10hz: 9.04057e-16, noise_limit_at_10hz: 1.0e-15, max_real_pole: -0.00121422, stable: true,
        settling_time_s: 9.91991, decay_time_s: 3.02072}
    R:
      gain: 0.00010422
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.9841, 3.0]
        - [9.2678, 3.0]
        - [9.2678, 3.0]
        - [9.2678, 3.0]
        - [9.2678, 3.0]
        poles:
        - [4.9193, 12.0]
        - [5.7392, 18.0]
        - [6.3131, 28.0]
        - [6.7231, 36.0]
        - [7.051, 44.0]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 5
      scales: [0.81989, 0.94569, 4.0]
      metrics: {phase_margin_deg: 66.8482, top_ugf_hz: 4.49774, gain_margin_db: 5.1789, modulus_margin: 0.498515,
        noise_at_10hz: 9.46257e-18, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.00149049, stable: true,
        settling_time_s: 8.42835, decay_time_s: 10.89}
    P:
      gain: 0.0020823
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.1882, 3.0]
        - [8.4468, 3.0]
        - [8.4468, 3.0]
        poles:
        - [5.0685, 4.7173]
        - [5.9133, 7.0759]
        - [6.5046, 11.007]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.84476, 0.86191, 1.5724]
      metrics: {phase_margin_deg: 92.6048, top_ugf_hz: 6.44007, gain_margin_db: null, modulus_margin: 0.502479,
        noise_at_10hz: 8.99458e-15, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.188334, stable: true,
        settling_time_s: 7.23973, decay_time_s: 3.88959}
    Y:
      gain: 0.03307
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.608, 3.0]
        - [8.8798, 3.0]
        - [8.8798, 3.0]
        poles:
        - [6.8322, 2.9664]
        - [7.9709, 4.4495]
        - [8.7679, 6.9215]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.1387, 0.9061, 0.98879]
      metrics: {phase_margin_deg: 34.1499, top_ugf_hz: 3.78262, gain_margin_db: 6.03273, modulus_margin: 0.496443,
        noise_at_10hz: 8.89147e-15, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.156796, stable: true,
        settling_time_s: 22.5076, decay_time_s: 6.37773}
  interrupted:
    L:
      gain: 18.175
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.8986, 3.0]
        - [9.1796, 3.0]
        - [9.1796, 3.0]
        poles:
        - [6.5984, 3.0591]
        - [7.6982, 4.5886]
        - [8.468, 7.1379]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0997, 0.93669, 1.0197]
      metrics: {phase_margin_deg: 31.3162, top_ugf_hz: 3.30079, gain_margin_db: 6.01463, modulus_margin: 0.495711,
        noise_at_10hz: 9.00007e-17, noise_limit_at_10hz: 1.0e-16, max_real_pole: -0.164454, stable: true,
        settling_time_s: 22.6965, decay_time_s: 6.08071}
    T:
      gain: 24.488
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [7.569, 3.0]
        - [7.808, 3.0]
        - [7.808, 3.0]
        poles:
        - [6.2379, 3.1071]
        - [7.2775, 4.6606]
        - [8.0053, 7.2498]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0396, 0.79674, 1.0357]
      metrics: {phase_margin_deg: 34.504, top_ugf_hz: 3.54751, gain_margin_db: 6.11374, modulus_margin: 0.489692,
        noise_at_10hz: 9.08285e-16, noise_limit_at_10hz: 1.0e-15, max_real_pole: -0.00149048, stable: true,
        settling_time_s: 24.4564, decay_time_s: 8.67439}
    V:
      gain: 5.6962
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.2144, 3.0]
        - [9.5054, 3.0]
        - [9.5054, 3.0]
        - [9.5054, 3.0]
        poles:
        - [6.0068, 3.4429]
        - [7.0079, 5.1644]
        - [7.7087, 8.0334]
        - [8.2093, 10.329]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [1.0011, 0.96994, 1.1476]
      metrics: {phase_margin_deg: 29.938, top_ugf_hz: 3.84201, gain_margin_db: 6.14779, modulus_margin: 0.488845,
        noise_at_10hz: 9.02258e-16, noise_limit_at_10hz: 1.0e-15, max_real_pole: -0.0012142, stable: true,
        settling_time_s: 10.1335, decay_time_s: 2.96588}
    R:
      gain: 0.0055811
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.7598, 3.0]
        - [9.0364, 3.0]
        - [9.0364, 3.0]
        - [9.0364, 3.0]
        poles:
        - [5.7945, 4.4616]
        - [6.7603, 6.6924]
        - [7.4363, 10.41]
        - [7.9192, 13.385]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.96575, 0.92208, 1.4872]
      metrics: {phase_margin_deg: 32.5979, top_ugf_hz: 4.65623, gain_margin_db: 5.92855, modulus_margin: 0.492371,
        noise_at_10hz: 8.87562e-15, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.00149047, stable: true,
        settling_time_s: 24.3118, decay_time_s: 8.62285}
    P:
      gain: 0.0035737
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.1783, 3.0]
        - [8.4366, 3.0]
        - [8.4366, 3.0]
        poles:
        - [5.0799, 6.0879]
        - [5.9265, 9.1318]
        - [6.5192, 14.205]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.84665, 0.86087, 2.0293]
      metrics: {phase_margin_deg: 88.4112, top_ugf_hz: 6.46129, gain_margin_db: null, modulus_margin: 0.502386,
        noise_at_10hz: 7.88233e-15, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.167514, stable: true,
        settling_time_s: 8.66511, decay_time_s: 4.22135}
    Y:
      gain: 0.017368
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
      metrics: {phase_margin_deg: 28.2314, top_ugf_hz: 3.00316, gain_margin_db: 10.4793, modulus_margin: 0.465777,
        noise_at_10hz: 1.67301e-16, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.0544004, stable: true,
        settling_time_s: 61.2868, decay_time_s: 18.3822}
  resonant:
    L:
      gain: 13.129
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
        - [9.1626, 3.0]
        - [9.452, 3.0]
        - [9.452, 3.0]
        poles:
        - [6.7508, 2.8091]
        - [7.876, 4.2137]
        - [8.6636, 6.5546]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.1251, 0.96449, 0.93637]
      metrics: {phase_margin_deg: 34.1985, top_ugf_hz: 3.47376, gain_margin_db: 5.92441, modulus_margin: 0.486733,
        noise_at_10hz: 8.97826e-17, noise_limit_at_10hz: 1.0e-16, max_real_pole: -0.206907, stable: true,
        settling_time_s: 16.787, decay_time_s: 4.83309}
    T:
      gain: 17.802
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
        - [9.1618, 3.0]
        - [9.4511, 3.0]
        - [9.4511, 3.0]
        poles:
        - [7.2323, 3.1253]
        - [8.4376, 4.6879]
        - [9.2814, 7.2923]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.2054, 0.9644, 1.0418]
      metrics: {phase_margin_deg: 36.254, top_ugf_hz: 3.73888, gain_margin_db: 5.94233, modulus_margin: 0.495234,
        noise_at_10hz: 8.44881e-16, noise_limit_at_10hz: 1.0e-15, max_real_pole: -0.00149049, stable: true,
        settling_time_s: 16.2422, decay_time_s: 9.48204}
    V:
      gain: 4.1513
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
        - [9.4662, 3.0]
        - [9.7651, 3.0]
        - [9.7651, 3.0]
        - [9.7651, 3.0]
        poles:
        - [6.098, 3.2157]
        - [7.1144, 4.8236]
        - [7.8258, 7.5034]
        - [8.334, 9.6472]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [1.0163, 0.99644, 1.0719]
      metrics: {phase_margin_deg: 30.628, top_ugf_hz: 3.90404, gain_margin_db: 5.92688, modulus_margin: 0.484663,
        noise_at_10hz: 9.05544e-16, noise_limit_at_10hz: 1.0e-15, max_real_pole: -0.00121421, stable: true,
        settling_time_s: 8.37559, decay_time_s: 2.47858}
    R:
      gain: 0.00032509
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
        - [13.179, 3.0]
        - [13.596, 3.0]
        - [13.596, 3.0]
        poles:
        - [5.0868, 12.0]
        - [5.9346, 18.0]
        - [6.5281, 28.0]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.8478, 1.3873, 4.0]
      metrics: {phase_margin_deg: 35.8268, top_ugf_hz: 4.51226, gain_margin_db: 6.59076, modulus_margin: 0.500606,
        noise_at_10hz: 4.1842e-16, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.00149049, stable: true,
        settling_time_s: 14.0133, decay_time_s: 9.25373}
    P:
      gain: 0.0023984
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
        - [8.846, 3.0]
        - [9.1253, 3.0]
        - [9.1253, 3.0]
        poles:
        - [5.1137, 4.7033]
        - [5.966, 7.0549]
        - [6.5626, 10.974]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.85229, 0.93115, 1.5678]
      metrics: {phase_margin_deg: 83.6691, top_ugf_hz: 6.47356, gain_margin_db: null, modulus_margin: 0.4818,
        noise_at_10hz: 3.10514e-15, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.207704, stable: true,
        settling_time_s: 7.73841, decay_time_s: 4.18797}
    Y:
      gain: 0.040504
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
        - [7.7684, 3.0]
        - [8.0137, 3.0]
        - [8.0137, 3.0]
        - [8.0137, 3.0]
        poles:
        - [6.1228, 2.516]
        - [7.1433, 3.774]
        - [7.8576, 5.8706]
        - [8.3679, 7.5479]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [1.0205, 0.81773, 0.83866]
      metrics: {phase_margin_deg: 35.4841, top_ugf_hz: 3.75554, gain_margin_db: 6.43689, modulus_margin: 0.498192,
        noise_at_10hz: 8.91968e-15, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.171766, stable: true,
        settling_time_s: 19.5326, decay_time_s: 5.82187}
  interrupted_generic_lowpass:
    Y:
      gain: 0.058408
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [7.9676, 3.0]
        - [8.2192, 3.0]
        - [8.2192, 3.0]
        poles:
        - [6.4648, 2.8653]
        - [7.5423, 4.2979]
        - [8.2965, 6.6857]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0775, 0.83869, 0.9551]
      metrics: {phase_margin_deg: 31.228, top_ugf_hz: 3.57432, gain_margin_db: 7.88432, modulus_margin: 0.499359,
        noise_at_10hz: 9.07807e-15, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.126199, stable: true,
        settling_time_s: 30.4145, decay_time_s: 7.92398}
  velocity:
    L:
      gain: 80.584
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 12.7426, decay_time_s: 2.89999}
    T:
      gain: 73.918
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 15.2206, decay_time_s: 11.5875}
    V:
      gain: 102.92
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 1.2444, decay_time_s: 0.240495}
    R:
      gain: 0.21441
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 13.4592, decay_time_s: 6.66516}
    P:
      gain: 0.10072
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 1.8094, decay_time_s: 0.624251}
    Y:
      gain: 0.23714
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 13.6329, decay_time_s: 3.43562}
