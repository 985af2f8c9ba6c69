# Settings of `quad-review` (quad_msgs_tools.review). Every number with its unit and source.
review:
  # Test-mass noise requirements, Strain & Shapiro 2012 Table I: ASD limit at 10 Hz,
  # falling as 1/f^2 from 10 to 30 Hz. Roll (L3.R) has no limit of its own (Sec. II).
  requirements:
    reference_hz: 10.0          # Hz, Table I reference frequency
    band_hz: [10.0, 30.0]       # Hz, band over which the limit falls as 1/f^2 (Table I)
    slope: -2.0                 # exponent of f in the limit (Table I: "falling as 1/f^2")
    limits_at_10hz:             # m/sqrt(Hz) for L, T, V; rad/sqrt(Hz) for P, Y (Table I)
      L3.L: 1.0e-20
      L3.T: 1.0e-17
      L3.V: 1.0e-17
      L3.P: 1.0e-17
      L3.Y: 1.0e-17
  settling:
    fractions: [0.02, 0.36787944117144233]   # 1: 2 % (paper Table II) and 1/e (paper Sec. VI)
    pre_s: 2.0                  # s, baseline window before a kick (suite choice: > 1/0.41 Hz mode period)
    max_window_s: 180.0         # s, longest response kept after a kick (suite choice: > 4x the paper's 43 s)
    min_quiet_s: 2.0            # s, a settling time counts only if the signal stays below the
                                #    threshold this long before the window ends (suite choice)
  welch:
    segment_s: 8.0              # s, Welch segment length (rounded to a power of two samples; 0.125 Hz bins)
    overlap: 0.5                # fraction, Hann window 50 % overlap (scipy.signal.welch default)
    asd_at_hz: 10.0             # Hz, frequency reported as asd_at_10hz (Table I)
  noise_spectrum:               # test-mass noise of the noise-only stretches (issue 17;
                                #   quad_msgs_tools.review.spectrum, docs/review.md)
    segment_s: [256.0, 64.0, 16.0, 8.0]  # s, candidate Hann segments, each rounded down to a
                                #   power of two samples; the longest with min_segments in the
                                #   noise-only stretches is used (suite choice: 256 s resolves
                                #   the damped modes (1/e 37-75 s) and leaks (f T)^-6)
    min_segments: 3             # count (suite choice)
    orders: [0, 2, 4, 6]        # differencing orders; per bin the one with the lowest floor
                                #   relative to its estimate (suite choice: d = 3-4 whitens the
                                #   test mass's f^-8 fall above the modes)
    overlap: 0.5                # fraction (Hann 50 %, as the Welch spectra)
    resolve_factor: 2.0         # an ASD is a measurement when >= this x its floor, else
                                #   "below the floor" (suite choice: the floor then adds
                                #   <= 12 % to it)
    main_lobe_bins: 4           # bins; Hann main lobe is +-2, the floor counts leakage beyond
    at_band_rel: 0.01           # relative half-width of the band reported at asd_at_hz
                                #   (9.9-10.1 Hz: 51 bins of 256 s; the budget uses the same)
    exclude:                    # transients kept out of the segments
      before_s: 2.0             # s before every event (event times are exact; margin)
      start_s: 0.0              # s at the start of the bag (0: the state events cover it)
      disturbance_s: 60.0       # s after a kick, trip or watchdog (suite choice: > the 1/e
                                #   decay of every design, 37-75 s for x with multi-mode
                                #   laws, so the tail is below the noise at 10 Hz)
      switch_s: 20.0            # s after a state change, and after a law switch's pre-roll
                                #   + cross-fade (2 x its ramp_time_s) or a gain ramp
      gain_ramp_s: 10.0         # s, gain-state ramp (config/gain_states.yaml ramp_time_s)
    hold_s: 5.0                 # s, samples held back so a late event still excludes them
  plots:
    overview_bin_s: 0.1         # s, bin of the min/max envelope kept for the whole run
    event_window_s: [5.0, 30.0] # s, time series shown before / after a non-kick event
    max_event_plots: 24         # count, events that get their own time-series figure
    max_points: 4000            # points per trace in a figure (decimated above that)
  latency:
    histogram_range_s: [1.0e-6, 100.0]   # s, log-spaced latency histogram range (suite choice)
    histogram_bins: 400                  # count; percentiles resolved to ~4 % (suite choice)
