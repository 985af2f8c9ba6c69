# ROS 2 parameters of the suite's nodes (ros__parameters format), read by quad-bringup and
# the XML launch file (`--params-file`). `/**/NAME` matches the node NAME in any namespace,
# so one file serves every suspension (/quad, /h1/etmx, ...). Units in each comment;
# "design choice" marks numbers chosen for this suite rather than taken from a source.

/**/sim:
  ros__parameters:
    sample_rate_hz: 256.0         # Hz; design choice: 10x above the 24 modes (<= 13 Hz) and the
                                  #   10 Hz noise band; the bring-up's default (--rate overrides)
    mode: lockstep                # lockstep (deterministic, /clock) | realtime (wall clock)
    realtime_clock: thread        # realtime sample clock: thread (drift-free) | timer (rclpy
                                  #   timer; skips ticks under load, measured in bench_ros)
    seed: 0                       # seed of the ground-motion and OSEM-noise streams
    perturb_seed: -1              # -1 = the nominal plant; N >= 0 runs model.perturbed(N), the
                                  #   paper's random assembly errors (a plant that is not the
                                  #   model the designs were made on; docs/ident.md)
    suspension: quad_aligo.yaml   # the plant: a YAML path or a name in config/ (its file
                                  #   names its OSEM layout; docs/suspensions.md)
    suspension_config: ""         # older name of `suspension`; used instead when set
    osem_config: ""               # OSEM layout replacing the suspension's own ('' = its own)
    duration_s: 0.0               # s of simulated time; 0 = until stopped (bring-up sets it)
    lockstep_timeout_s: 10.0      # s wall; a drive later than this counts as a miss (design
                                  #   choice: a miss breaks lockstep determinism, and a 2 s
                                  #   timeout (400x the p99 round trip of ~5 ms) still missed
                                  #   once at load 8.9 on 2 cores; a dead damping node is
                                  #   noticed by bring-up's process monitor long before)
    lockstep_peers: 1             # drive publishers (the damping node) to wait for
    wait_for_subscribers: 0       # osem subscribers to wait for (bring-up sets 1-3)
    start_wait_s: 20.0            # s wall; start anyway after this, with a warning
    clock_period_s: 0.01          # s of simulated time between /clock messages in lockstep;
                                  #   design choice: the followers only run timers on it
                                  #   (stale check, diagnostics) and the bring-up times its
                                  #   switches by it, 10 ms is plenty; +15 % steps/s measured
    publish_truth: true           # publish every stage's Euler displacement on `truth`
    history_depth: 1000           # samples kept by the osem/truth//clock publishers for a
                                  #   reliable reader that lags (design choice: ~4 s at 256 Hz)
    wait_for_event_readers: 0     # events readers to wait for before the run (bring-up sets it)
    summary_path: ""              # JSON run summary at the end ('' = none; bring-up sets it)
    exit_when_done: false         # end the process at duration_s (bring-up sets it)
    truth_decimation: 1           # publish truth every N-th sample (1 = all)
    ground: true                  # suspension-point motion on (config/noise.yaml spectra)
    sensor_noise: true            # OSEM noise on (config/noise.yaml, 7e-11 m/sqrt(Hz) at 10 Hz)
    ground_scale: 1.0             # factor on the ground-motion ASD (1 = as measured)
    sensor_noise_scale: 1.0       # factor on the OSEM-noise ASD (1 = paper's value)
    fault_channel: ""             # OSEM of an injected sinusoidal fault ('' = none)
    fault_amplitude_m: 0.0        # m, amplitude of the injected fault (0 = none)
    fault_frequency_hz: 3.0       # Hz, design choice: inside the watchdog band

/**/damping:
  ros__parameters:
    sample_rate_hz: 256.0         # Hz, must equal the simulator's (bring-up sets both)
    control_law: simple           # multi-mode (Sec. VI): the simple differentiator. The paper's
                                  #   best, interrupted, is unstable in L with the current
                                  #   design file (closed loop grows to the coil limit), so not
                                  #   the default

    gain_state: damping           # named gains of config/gain_states.yaml (fast damping)
    damping_enabled: true         # the supervisor turns it off in SAFE and TRIPPED
    ramp_time_s: 5.0              # s; design choice: > 1.5 periods of the lowest mode (0.33 Hz)
                                  #   so a law switch is bumpless (the switcher also pre-rolls
                                  #   the incoming law for one ramp time)
    disable_ramp_time_s: 0.02     # s; ramp to zero on damping_enabled=false (SAFE, TRIPPED):
                                  #   near-immediate like LIGO's watchdog cut; a sensor fault
                                  #   must not drive the coils for long
    output_limit_n: 0.1           # N per coil; design choice: 5x the largest drive of the
                                  #   default kick response (1.8e-2 N, simple law) and 100x the
                                  #   ground-driven drive, so a faulty sensor can only shake the
                                  #   suspension a little before the watchdog cuts the drive
                                  #   (config/gain_states.yaml's 1 N is the laws' own backstop)
    stale_timeout_s: 0.5          # s without osem before the drives ramp to zero (design
                                  #   choice: 128 samples at 256 Hz)
    stale_wall_timeout_s: 10.0    # s wall (steady clock) without osem before the drives ramp
                                  #   to zero: a dead lockstep simulator stops the node clock,
                                  #   so only the wall clock notices (design choice: the
                                  #   simulator's own lockstep_timeout_s)
    stamp_window_s: 1.0           # s; an osem stamp out of step with the node clock by more
                                  #   (against the offset learnt from the stream) is dropped
                                  #   (design choice: 100x the lockstep /clock period, far
                                  #   above transport jitter; a sample that late is useless)
    osem_range_m: 1.0e-3          # m; a reading beyond +-1 mm is implausible and replaced by
                                  #   the last good one, like a non-finite one. Source: a
                                  #   BOSEM's full linear range is ~0.7 mm (Carbone et al.,
                                  #   CQG 29 115005 (2012)) and readings are relative to the
                                  #   working point
    osem_reliability: reliable    # osem subscription: reliable (matches only reliable
                                  #   publishers; lockstep needs it) | best_effort (matches
                                  #   both; a driver's sensor-data QoS; lost samples stay lost)
    drive_reliability: reliable   # drive/wrench publishers: reliable | best_effort
    autostart: true               # configure + activate at start (false: a managed node;
                                  #   bring-up drives its lifecycle transitions itself)
    gain.L: 1.0                   # per-DOF multipliers on the gain state (1 = as designed)
    gain.T: 1.0
    gain.V: 1.0
    gain.R: 1.0
    gain.P: 1.0
    gain.Y: 1.0
    suspension: quad_aligo.yaml   # the plant (a YAML path or a name in config/); must be the
                                  #   simulator's (bring-up sets both), read-only
    designs: ""                   # design bundle directory ('' = the suspension's own: for
                                  #   the quad config/ itself); its fingerprint is checked at
                                  #   configure; settable at run time: swaps the bundle
                                  #   (docs/suspensions.md, "Swapping the bundle at run time")
    gain_states_file: gain_states.yaml        # config/ file, read-only
    multimode_design: multimode_design.yaml   # config/ file, read-only
    modal_design: modal_design.yaml           # config/ file, read-only
    publish_wrench: true          # publish damping/wrench (the law's Euler output)
    history_depth: 1000           # samples kept by the drive/wrench publishers for a reliable
                                  #   reader that lags (design choice: ~4 s at 256 Hz; a
                                  #   reader lagging by more loses samples)
    wrench_decimation: 1          # publish it for every N-th answered sample (1 = all)
    diagnostics_period_s: 1.0     # s wall (steady clock; the stale check runs on it too)
    law_schedule: ""              # scheduled law switches 'T:LAW,...' [s]; bring-up sets it
                                  #   from --switch-at ('' = none)
    excitation: "off"             # excitation injection (issue 16): off | multisine | sweep |
                                  #   noise; a kind starts one record, the node sets it back
                                  #   to off at the end
    excitation_dofs: L            # excited Euler DOFs, 'L' or 'L,T,...'
    excitation_band_hz: [0.1, 5.0]  # Hz; design choice: the supervisor's band, where the 22
                                  #   damped modes lie (paper Sec. II)
    excitation_amplitude: 5.0e-3  # N (L,T,V) or N m (R,P,Y) rms per DOF; design choice: ~4x
                                  #   lower than the default kick response's 1.8e-2 N peak
                                  #   drive, far below the watchdog's trip level in motion,
                                  #   well above the ground-driven drive
    excitation_period_s: 20.0     # s; design choice: 0.05 Hz resolution, 99 lines in 0.1-5 Hz
    excitation_periods: 4         # measured periods (design choice: 4 averages per line)
    excitation_settle_periods: 1  # periods discarded first (design choice: 20 s > 1/e times
                                  #   of the damped modes but the slowest; raise it open loop)
    excitation_ramp_s: 2.0        # s raised-cosine ramp on and off (design choice: > 0.5 periods
                                  #   of the lowest mode, 0.33 Hz: no kick)
    excitation_seed: 0            # seed of the multisine phases / the noise
    excitation_orthogonal: true   # multisine: each DOF its own interleaved lines
    excitation_shaping: flat      # multisine line amplitudes: flat | pink (~ 1/sqrt(f))
    excitation_budget_fraction: 0.5  # the excitation's peak coil force <= 0.5 x output_limit_n
                                  #   (design choice: half the limit is left to the law)

/**/supervisor:
  ros__parameters:
    fs: 256.0                     # Hz, sample rate of the streams (bring-up sets it)
    damping_node: damping         # node whose parameters it sets (same namespace)
    damping_gain_state: damping   # gain state in DAMPING (config/gain_states.yaml)
    damped_gain_state: damped     # gain state in DAMPED (config/gain_states.yaml)
    band_hz: [0.1, 5.0]           # Hz, band-limited rms band: the 22 modes that must be damped
                                  #   lie below 5 Hz (paper Sec. II); the V bounce (8.8 Hz) and
                                  #   roll (12.5 Hz) modes, which no law damps, are kept out
    band_order: 4                 # Butterworth order of each band edge: 8.8 Hz at -20 dB
    rms_time_s: 2.0               # s, averaging time of the mean square for settling (design choice)
    watchdog_time_s: 0.25         # s, averaging time of the watchdog's mean square and
                                  #   saturated fraction (design choice: trips a 1e-3 m fault in ~50 ms)
    settle_rms_m: 2.5e-7          # m; DAMPED once every OSEM BLRMS is below. Design choice:
                                  #   2.5x the damped ground-driven level (0.8-1.0e-7 m with the
                                  #   simple, velocity, modal and hybrid laws; undamped 1.4e-6)
    settle_hold_s: 5.0            # s the rms must stay below settle_rms_m
    redamp_rms_m: -1.0            # m; DAMPED -> DAMPING above it; -1 = never
    trip_rms_m: 5.0e-4            # m; watchdog: any OSEM BLRMS above it trips. Design choice:
                                  #   350x the motion of the default 1e-3 N s kick (1.4e-6 m
                                  #   undamped), above what the saturated drive burst of a
                                  #   sensor fault leaves behind before the trip cuts it
                                  #   (2.5e-4 m measured), and inside a BOSEM's ~0.7 mm range
    output_limit_n: 0.1           # N, the damping node's output_limit_n
    saturation_level: 0.999       # a sample counts as saturated at |u| >= 0.999 limit
    trip_saturation_fraction: 0.5 # watchdog: averaged fraction of saturated samples above it
    clear_fraction: 0.7           # watchdog clears below 0.7 x its thresholds (hysteresis)
    trip_holdoff_s: 5.0           # s the watchdog must stay clear before TRIPPED -> DAMPING
    saturation_grace_s: 15.0      # s after engaging (SAFE/TRIPPED -> damping) during which drive
                                  #   saturation cannot trip (the BLRMS watchdog still can).
                                  #   Design choice: the damping node pre-rolls the law for one
                                  #   ramp_time_s (5 s) and cross-fades it in over another (5 s);
                                  #   offline, re-engaging after a trip whose cut came 1.6 s late
                                  #   saturated the drive (above the clear level) for up to 9.5 s,
                                  #   and a saturation trip there left the suspension undamped
    engage_after_s: 2.0           # s after start SAFE -> DAMPING; -1 = only on request
    initial_state: SAFE
    auto_recover: true
    evaluate_period_s: 0.02       # s of simulated time between evaluations (watchdog latency)
    metrics_period_s: 5.0         # s on the node clock between supervisor/metrics messages
    param_timeout_s: 10.0         # s wall to wait for the damping node's answer (design
                                  #   choice: a 2 s bound counted 43 "failures" of sets that
                                  #   were only slow, at load 6.5 on 2 cores)
    summary_path: ""              # JSON summary at shutdown ('' = none; bring-up sets it)
    history_depth: 1000           # samples kept by its osem/drive/truth subscriptions for a
                                  #   lag (bring-up sets the run's length in lockstep)
    block_intake: true            # realtime: osem, drive and truth taken in blocks once per
                                  #   evaluate_period_s, not one executor wake-up per message
                                  #   (bench/bench_intake.py; issue 18); under use_sim_time,
                                  #   and with false, one callback per message
    silence_timeout_s: 2.0        # s wall without osem (or, while osem flows, without drive):
                                  #   trip and ERROR (design choice: 4x the damping node's
                                  #   stale_timeout_s, 512 samples at 256 Hz)
    silence_timeout_sim_s: 10.0   # s wall: the same on simulated time (lockstep), where a slow
                                  #   run pauses the streams legitimately: a supervisor lagging
                                  #   behind /clock saw 2.6 s of "silence" on the node clock at
                                  #   load 4 (design choice: the simulator's lockstep_timeout_s)
    suspension: ""                # the suspension whose control.supervisor thresholds replace the
                                  #   shipped values above still at them at start ('' = none:
                                  #   these are the thresholds). The launch file sets it;
                                  #   quad-bringup resolves them itself (docs/suspensions.md)

/**/recorder:
  ros__parameters:
    storage: mcap                 # rosbag2 storage: mcap (Foxglove, ros2 bag info) | sqlite3
    queue_size: 100000            # messages buffered for the writer thread (bounded memory:
                                  #   ~20 s of all suite topics at 256 Hz; design choice)
    flush_period_s: 1.0           # s; a killed recorder loses at most this much
    intake_period_s: 0.02         # s; realtime: the per-sample topics taken in blocks this
                                  #   often and logged at the middleware's receive time
                                  #   (0, and under use_sim_time: one callback per message)
