# Multi-mode designs of double example (20 kg + 40 kg) (suspensions/double_example/suspension.yaml), part of a design bundle (bundle.yaml).
# Design inputs: those of config/multimode_design.yaml (units and sources there),
# with this suspension's noise limits (targets.noise_limits, m or rad /sqrt(Hz)
# at 10 Hz on its lowest stage) and the loop delay of the bundle's rate
# (targets.loop_delay_s, s).
design_inputs:
  targets:
    phase_margin_deg: 30.0
    noise_frequency_hz: 10.0
    noise_limits: {L: 1.0e-14, T: 1.0e-13, V: 1.0e-13, R: 1.0e-12, P: 1.0e-12, Y: 1.0e-12}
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
generated_by: quad-design bundle --suspension suspensions/double_example/suspension.yaml --rate 256
generated_utc: '2026-12-18'
designs:
  simple:
    L:
      gain: 83.703
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [10.399, 3.0]
        - [10.727, 3.0]
        - [10.727, 3.0]
        poles:
        - [7.2976, 2.1446]
        - [8.5139, 3.2169]
        - [9.3653, 5.004]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.2163, 1.0946, 0.71486]
      metrics: {phase_margin_deg: 2.56336, top_ugf_hz: 6.87095, gain_margin_db: 35.46, modulus_margin: 0.00601546,
        noise_at_10hz: 1.36577e-14, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.021775, stable: true,
        settling_time_s: 43.3828, decay_time_s: 32.7614}
    T:
      gain: 116.93
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [7.3806, 3.0]
        - [7.6137, 3.0]
        - [7.6137, 3.0]
        poles:
        - [6.125, 2.6427]
        - [7.1458, 3.9641]
        - [7.8604, 6.1663]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0208, 0.77691, 0.8809]
      metrics: {phase_margin_deg: 41.8361, top_ugf_hz: 6.1088, gain_margin_db: 25.2889, modulus_margin: 0.495705,
        noise_at_10hz: 8.9787e-14, noise_limit_at_10hz: 1.0e-13, max_real_pole: -0.00814308, stable: true,
        settling_time_s: 10.436, decay_time_s: 2.4247}
    V:
      gain: 36.085
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.4742, 3.0]
        - [8.7418, 3.0]
        - [8.7418, 3.0]
        poles:
        - [6.5884, 1.7581]
        - [7.6865, 2.6372]
        - [8.4552, 4.1023]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.0981, 0.89202, 0.58604]
      metrics: {phase_margin_deg: 35.5126, top_ugf_hz: 5.31768, gain_margin_db: 8.95339, modulus_margin: 0.489172,
        noise_at_10hz: 8.85691e-14, noise_limit_at_10hz: 1.0e-13, max_real_pole: -0.811593, stable: true,
        settling_time_s: 4.36278, decay_time_s: 1.23214}
    R:
      gain: 1.0441
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [6.7626, 3.0]
        - [6.9761, 3.0]
        - [6.9761, 3.0]
        poles:
        - [3.4131, 1.2521]
        - [3.982, 1.8782]
        - [4.3802, 2.9216]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.56886, 0.71185, 0.41738]
      metrics: {phase_margin_deg: 48.957, top_ugf_hz: 1.73923, gain_margin_db: 8.62844, modulus_margin: 0.557716,
        noise_at_10hz: 2.90614e-13, noise_limit_at_10hz: 1.0e-12, max_real_pole: -0.00814308, stable: true,
        settling_time_s: 0.978052, decay_time_s: 0.334388}
    P:
      gain: 0.69156
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [7.9294, 3.0]
        - [8.1798, 3.0]
        - [8.1798, 3.0]
        poles:
        - [3.4302, 0.6]
        - [4.0019, 0.9]
        - [4.4021, 1.4]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.5717, 0.83467, 0.2]
      metrics: {phase_margin_deg: 162.879, top_ugf_hz: 6.97722, gain_margin_db: 49.8188, modulus_margin: 0.597085,
        noise_at_10hz: 1.86603e-13, noise_limit_at_10hz: 1.0e-12, max_real_pole: -0.021775, stable: true,
        settling_time_s: 2.14449, decay_time_s: 1.2738}
    Y:
      gain: 1.6356
      modules:
      - name: simple
        zeros: [0.04]
        poles: [40.0]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.5745, 3.0]
        - [9.8769, 3.0]
        - [9.8769, 3.0]
        - [9.8769, 3.0]
        poles:
        - [9.5259, 1.7879]
        - [11.114, 2.6818]
        - [12.225, 4.1717]
        - [13.019, 5.3637]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [1.5877, 1.0078, 0.59596]
      metrics: {phase_margin_deg: 45.8762, top_ugf_hz: 20.3671, gain_margin_db: 9.77243, modulus_margin: 0.542095,
        noise_at_10hz: 9.04788e-13, noise_limit_at_10hz: 1.0e-12, max_real_pole: -1.18191, stable: true,
        settling_time_s: 3.87388, decay_time_s: 0.846089}
  truncated:
    L:
      gain: 91.441
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.4061, 3.0]
        - [9.7031, 3.0]
        - [9.7031, 3.0]
        poles:
        - [7.3444, 2.5846]
        - [8.5684, 3.877]
        - [9.4253, 6.0308]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.2241, 0.99012, 0.86155]
      metrics: {phase_margin_deg: 37.0338, top_ugf_hz: 3.2268, gain_margin_db: 6.6349, modulus_margin: 0.497399,
        noise_at_10hz: 8.89336e-15, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.42377, stable: true,
        settling_time_s: 10.1082, decay_time_s: 2.35977}
    T:
      gain: 96.994
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [9.9109, 3.0]
        - [10.224, 3.0]
        - [10.224, 3.0]
        poles:
        - [8.1302, 4.3294]
        - [9.4853, 6.4941]
        - [10.434, 10.102]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.355, 1.0433, 1.4431]
      metrics: {phase_margin_deg: 44.201, top_ugf_hz: 3.46883, gain_margin_db: 5.99673, modulus_margin: 0.498639,
        noise_at_10hz: 9.15287e-14, noise_limit_at_10hz: 1.0e-13, max_real_pole: -0.00128918, stable: true,
        settling_time_s: 12.5973, decay_time_s: 2.98963}
    V:
      gain: 37.828
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.1956, 3.0]
        - [8.4544, 3.0]
        - [8.4544, 3.0]
        poles:
        - [6.7025, 4.1672]
        - [7.8196, 6.2508]
        - [8.6016, 9.7234]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.1171, 0.8627, 1.3891]
      metrics: {phase_margin_deg: 34.0173, top_ugf_hz: 5.12715, gain_margin_db: 6.49849, modulus_margin: 0.52296,
        noise_at_10hz: 9.26253e-14, noise_limit_at_10hz: 1.0e-13, max_real_pole: -0.759204, stable: true,
        settling_time_s: 4.7422, decay_time_s: 1.31717}
    R:
      gain: 0.93425
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [6.2077, 3.0]
        - [6.4037, 3.0]
        - [6.4037, 3.0]
        poles:
        - [3.2514, 1.8562]
        - [3.7933, 2.7844]
        - [4.1726, 4.3312]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.54189, 0.65344, 0.61875]
      metrics: {phase_margin_deg: 41.4913, top_ugf_hz: 1.66356, gain_margin_db: 6.67553, modulus_margin: 0.492746,
        noise_at_10hz: 1.47025e-13, noise_limit_at_10hz: 1.0e-12, max_real_pole: -0.00347583, stable: true,
        settling_time_s: 1.84481, decay_time_s: 0.457321}
    P:
      gain: 0.33425
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [19.783, 3.0]
        - [20.408, 3.0]
        - [20.408, 3.0]
        poles:
        - [4.7133, 0.6]
        - [5.4988, 0.9]
        - [6.0487, 1.4]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.78555, 2.0825, 0.2]
      metrics: {phase_margin_deg: 40.0711, top_ugf_hz: 7.16483, gain_margin_db: 24.8615, modulus_margin: 0.511839,
        noise_at_10hz: 3.42207e-13, noise_limit_at_10hz: 1.0e-12, max_real_pole: -0.430796, stable: true,
        settling_time_s: 2.11969, decay_time_s: 1.12472}
    Y:
      gain: 1.3847
      modules:
      - name: truncated
        zeros: [0.04]
        poles: [40.0, 3.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [7.6973, 3.0]
        - [7.9404, 3.0]
        - [7.9404, 3.0]
        poles:
        - [6.6724, 2.8163]
        - [7.7845, 4.2245]
        - [8.5629, 6.5715]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.1121, 0.81024, 0.93878]
      metrics: {phase_margin_deg: 34.5991, top_ugf_hz: 4.04931, gain_margin_db: 8.81096, modulus_margin: 0.502966,
        noise_at_10hz: 9.04585e-13, noise_limit_at_10hz: 1.0e-12, max_real_pole: -0.825646, stable: true,
        settling_time_s: 5.13729, decay_time_s: 1.21117}
  interrupted:
    L:
      gain: 123.55
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [8.4574, 3.0]
        - [8.7244, 3.0]
        - [8.7244, 3.0]
        poles:
        - [6.8711, 4.851]
        - [8.0163, 7.2765]
        - [8.8179, 11.319]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.1452, 0.89025, 1.617]
      metrics: {phase_margin_deg: 43.0406, top_ugf_hz: 2.67624, gain_margin_db: 6.09501, modulus_margin: 0.505733,
        noise_at_10hz: 8.86277e-15, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.0369374, stable: true,
        settling_time_s: 13.9852, decay_time_s: 3.40855}
    T:
      gain: 153.99
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [7.7932, 3.0]
        - [8.0393, 3.0]
        - [8.0393, 3.0]
        poles:
        - [6.7359, 5.6842]
        - [7.8586, 8.5263]
        - [8.6444, 13.263]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.1227, 0.82034, 1.8947]
      metrics: {phase_margin_deg: 46.3818, top_ugf_hz: 3.09868, gain_margin_db: 5.99329, modulus_margin: 0.498928,
        noise_at_10hz: 3.78782e-14, noise_limit_at_10hz: 1.0e-13, max_real_pole: -0.0178414, stable: true,
        settling_time_s: 17.4865, decay_time_s: 4.26942}
    V:
      gain: 42.205
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [7.8276, 3.0]
        - [8.0748, 3.0]
        - [8.0748, 3.0]
        poles:
        - [6.6227, 12.0]
        - [7.7265, 18.0]
        - [8.4991, 28.0]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.1038, 0.82396, 4.0]
      metrics: {phase_margin_deg: 63.0871, top_ugf_hz: 4.88232, gain_margin_db: 7.91611, modulus_margin: 0.496951,
        noise_at_10hz: 8.19107e-14, noise_limit_at_10hz: 1.0e-13, max_real_pole: -0.414021, stable: true,
        settling_time_s: 8.46308, decay_time_s: 2.41534}
    R:
      gain: 1.0761
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [7.0156, 3.0]
        - [7.2371, 3.0]
        - [7.2371, 3.0]
        poles:
        - [2.9864, 2.886]
        - [3.4841, 4.3289]
        - [3.8325, 6.7339]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.49773, 0.73848, 0.96199]
      metrics: {phase_margin_deg: 33.5366, top_ugf_hz: 1.55317, gain_margin_db: 5.87485, modulus_margin: 0.491055,
        noise_at_10hz: 1.41072e-14, noise_limit_at_10hz: 1.0e-12, max_real_pole: -0.0194273, stable: true,
        settling_time_s: 2.5625, decay_time_s: 0.684727}
    P:
      gain: 0.59915
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [7.0192, 3.0]
        - [7.2409, 3.0]
        - [7.2409, 3.0]
        - [7.2409, 3.0]
        poles:
        - [4.4264, 1.0376]
        - [5.1641, 1.5564]
        - [5.6805, 2.421]
        - [6.0494, 3.1128]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.73773, 0.73886, 0.34586]
      metrics: {phase_margin_deg: 158.964, top_ugf_hz: 6.97797, gain_margin_db: null, modulus_margin: 0.500733,
        noise_at_10hz: 4.40888e-13, noise_limit_at_10hz: 1.0e-12, max_real_pole: -0.0369389, stable: true,
        settling_time_s: 2.79957, decay_time_s: 1.21109}
    Y:
      gain: 0.62825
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
      metrics: {phase_margin_deg: 29.0403, top_ugf_hz: 2.91629, gain_margin_db: 8.59288, modulus_margin: 0.475004,
        noise_at_10hz: 5.02861e-15, noise_limit_at_10hz: 1.0e-12, max_real_pole: -0.26564, stable: true,
        settling_time_s: 13.8267, decay_time_s: 3.76449}
  resonant:
    L:
      gain: 133.89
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
        - [8.572, 3.0]
        - [8.8427, 3.0]
        - [8.8427, 3.0]
        poles:
        - [6.864, 2.7485]
        - [8.0081, 4.1228]
        - [8.8089, 6.4132]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.144, 0.90232, 0.91617]
      metrics: {phase_margin_deg: 36.6772, top_ugf_hz: 3.46553, gain_margin_db: 5.99932, modulus_margin: 0.490169,
        noise_at_10hz: 8.93727e-15, noise_limit_at_10hz: 1.0e-14, max_real_pole: -0.222073, stable: true,
        settling_time_s: 7.17237, decay_time_s: 1.54333}
    T:
      gain: 178.8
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
        - [9.658, 3.0]
        - [9.9629, 3.0]
        - [9.9629, 3.0]
        poles:
        - [8.0256, 3.4126]
        - [9.3632, 5.1189]
        - [10.3, 7.9627]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.3376, 1.0166, 1.1375]
      metrics: {phase_margin_deg: 36.9316, top_ugf_hz: 4.04009, gain_margin_db: 6.32423, modulus_margin: 0.502378,
        noise_at_10hz: 8.96341e-14, noise_limit_at_10hz: 1.0e-13, max_real_pole: -0.042206, stable: true,
        settling_time_s: 7.61801, decay_time_s: 1.57047}
    V:
      gain: 95.773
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
        - [5.4519, 3.0]
        - [5.6241, 3.0]
        - [5.6241, 3.0]
        - [5.6241, 3.0]
        poles:
        - [3.4384, 1.0146]
        - [4.0115, 1.522]
        - [4.4127, 2.3675]
        - [4.6992, 3.0439]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.57307, 0.57388, 0.33822]
      metrics: {phase_margin_deg: 124.245, top_ugf_hz: 4.72305, gain_margin_db: 49.3513, modulus_margin: 0.505387,
        noise_at_10hz: 1.05225e-14, noise_limit_at_10hz: 1.0e-13, max_real_pole: -0.501648, stable: true,
        settling_time_s: 4.18332, decay_time_s: 1.92585}
    R:
      gain: 1.0396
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
        - [6.9547, 3.0]
        - [7.1743, 3.0]
        - [7.1743, 3.0]
        - [7.1743, 3.0]
        poles:
        - [4.2449, 1.4474]
        - [4.9524, 2.1711]
        - [5.4477, 3.3773]
        - [5.8014, 4.3423]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 4
      scales: [0.70749, 0.73207, 0.48248]
      metrics: {phase_margin_deg: 58.9728, top_ugf_hz: 1.56752, gain_margin_db: 9.57643, modulus_margin: 0.666302,
        noise_at_10hz: 1.26604e-13, noise_limit_at_10hz: 1.0e-12, max_real_pole: -0.0460219, stable: true,
        settling_time_s: 1.58746, decay_time_s: 1.54078}
    P:
      gain: 0.86917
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
        - [10.923, 3.0]
        - [11.268, 3.0]
        - [11.268, 3.0]
        poles:
        - [3.794, 0.6]
        - [4.4263, 0.9]
        - [4.8689, 1.4]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.63233, 1.1498, 0.2]
      metrics: {phase_margin_deg: 33.6926, top_ugf_hz: 7.00702, gain_margin_db: null, modulus_margin: 0.495047,
        noise_at_10hz: 1.53718e-14, noise_limit_at_10hz: 1.0e-12, max_real_pole: -0.176789, stable: true,
        settling_time_s: 2.8626, decay_time_s: 1.03984}
    Y:
      gain: 1.8163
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
        - [8.1676, 3.0]
        - [8.4255, 3.0]
        - [8.4255, 3.0]
        poles:
        - [7.0604, 2.6342]
        - [8.2372, 3.9514]
        - [9.0609, 6.1465]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [1.1767, 0.85974, 0.87808]
      metrics: {phase_margin_deg: 33.1521, top_ugf_hz: 4.00267, gain_margin_db: 10.7115, modulus_margin: 0.499014,
        noise_at_10hz: 8.83086e-13, noise_limit_at_10hz: 1.0e-12, max_real_pole: -1.49796, stable: true,
        settling_time_s: 3.37418, decay_time_s: 0.667575}
  interrupted_generic_lowpass:
    Y:
      gain: 2.2639
      modules:
      - name: interrupted
        zeros: [0.04, 2.0]
        poles: [0.75, 4.5]
        gain: 1.0
        gain_at_hz: null
      - name: lowpass
        zeros:
        - [6.5755, 3.0]
        - [6.7832, 3.0]
        - [6.7832, 3.0]
        poles:
        - [5.6904, 3.6697]
        - [6.6388, 5.5046]
        - [7.3026, 8.5627]
        gain: 1.0
        gain_at_hz: 0.0
      stages: 3
      scales: [0.94839, 0.69216, 1.2232]
      metrics: {phase_margin_deg: 42.1299, top_ugf_hz: 3.80103, gain_margin_db: 6.11024, modulus_margin: 0.495265,
        noise_at_10hz: 6.05544e-13, noise_limit_at_10hz: 1.0e-12, max_real_pole: -0.516401, stable: true,
        settling_time_s: 7.79994, decay_time_s: 1.93648}
  velocity:
    L:
      gain: 440.3
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 7.48845, decay_time_s: 1.69569}
    T:
      gain: 473.15
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 9.64343, decay_time_s: 3.25514}
    V:
      gain: 841.4
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 0.703804, decay_time_s: 0.11175}
    R:
      gain: 37.584
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 1.69348, decay_time_s: 0.775828}
    P:
      gain: 8.5359
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 1.70835, decay_time_s: 6.217}
    Y:
      gain: 6.7803
      modules:
      - name: velocity
        zeros: [0.0]
        poles: [50.0]
        gain: 1.0
        gain_at_hz: null
      metrics: {settling_time_s: 3.63164, decay_time_s: 0.775542}
