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
  plots:
    overview_bin_s: 0.1         # s, bin of the min/max envelope kept for the whole run
    event_window_s: [5.0, 30.0] # s, time series shown before / after a non-kick event
    max_event_plots: 24         # count, events that get their own time-series figure
    max_points: 4000            # points per trace in a figure (decimated above that)
  latency:
    histogram_range_s: [1.0e-6, 100.0]   # s, log-spaced latency histogram range (suite choice)
    histogram_bins: 400                  # count; percentiles resolved to ~4 % (suite choice)
