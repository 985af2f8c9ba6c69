# Noise models of the plant simulator: OSEM sensor noise and suspension-point motion.
# Read by quad_plant_sim.noise (load_noise_config). ASDs are one-sided amplitude spectral
# densities [unit/sqrt(Hz)].

osem:
  # Per-sensor shadow-sensor (BOSEM) readout noise, the same for all six top-mass OSEMs
  # and independent between them. Knots [frequency Hz, ASD m/sqrt(Hz)] from the public
  # LIGO damping studies quoted in quad-parameters.md ("OSEM (BOSEM) noise ... about
  # 7e-11 m/sqrt(Hz) flat above 10 Hz, 9e-11 at 3 Hz, 1.2e-10 at 1 Hz, 1.25e-8 at
  # 0.1 Hz"); the 10 Hz value is the paper's 0.07 nm/sqrt(Hz) (Strain & Shapiro 2012,
  # Sec. II).
  knots:
    - [0.1, 1.25e-8]
    - [1.0, 1.2e-10]
    - [3.0, 9.0e-11]
    - [10.0, 7.0e-11]
  # Between knots: monotone cubic (PCHIP) in log10(ASD) vs log10(f), which is smooth
  # (continuous slope) and never overshoots the knots. Above the last knot: flat (the
  # spec says flat above 10 Hz). Guard knots one decade outside (on the extrapolations)
  # make the joints smooth.
  # Below the first knot the spec says nothing. 'flat' holds 1.25e-8 m/sqrt(Hz)
  # (assumption: bounded, 4e-9 m rms from 4 mHz to 0.1 Hz; a kink at 0.1 Hz, the edge
  # of the spec); 'slope' continues the first interval's f^-2.02, which diverges
  # towards DC (about 0.5 um rms from the 3.9 mHz bins of the synthesis) and would swamp
  # the readings with drift.
  below_first_knot: flat   # 'flat' or 'slope'

suspoint:
  # Default L spectrum: the measured suspension-point ASD shipped in
  # quad_plant_sim/data/suspoint_L.mat (LHO ETMX GS13, ER7, LIGO T1500318; via
  # rxa254/LIGO-Controls-Problems), interpolated linearly in log-log between its
  # 12800 points (7.8 mHz to 100 Hz).
  model: measured          # 'measured' or 'broken_power_law' (fit below)
  # Outside the measured band: below 7.8 mHz nothing is synthesised (ASD 0; no data, and
  # the simulator's runs are minutes long); above 100 Hz the 100 Hz value is held
  # (2.1e-14 m/sqrt(Hz); conservative, the stages filter it anyway).
  below_data: zero         # 'zero' or 'hold'
  # The other five DOFs are not measured in this data set. Assumptions, each a factor on
  # the L spectrum; all six DOFs are synthesised independently (uncorrelated).
  dofs:
    L: {scale: 1.0}        # [m/m] the measured spectrum itself
    # T: the isolation table is symmetric in x and y (same sensors and loops in both
    # horizontal directions), so T is taken equal to L.
    T: {scale: 1.0}        # [m/m] assumption
    # V: the aLIGO seismic-isolation requirement is one translational curve for all
    # three directions (its 2e-13 m/sqrt(Hz) at 10 Hz matches the measured L, 2.2e-13),
    # so V is taken equal to L (assumption; real vertical residuals differ by a factor
    # of a few either way depending on frequency).
    V: {scale: 1.0}        # [m/m] assumption
    # Angles: a table tilt (R, P) is differential vertical motion, a yaw differential
    # horizontal motion, of points about one lever length apart. Lever 1 m, the order of
    # the isolated table's radius: R, P = V / 1 m, Y = T / 1 m [rad per m of the source
    # spectrum]. This likely overestimates tilt at the microseism, where the horizontal
    # motion is mostly true translation; configurable here.
    R: {from: V, lever_m: 1.0}
    P: {from: V, lever_m: 1.0}
    Y: {from: T, lever_m: 1.0}
  # Optional analytic alternative: a continuous broken power law a * f^-b per band,
  # fitted (least squares in log10 ASD over 1/100-decade bins, breakpoints free,
  # starting from the values below) to the measured L data over the fit band.
  # Result (bench/bench_noise.py, bench/results/noise.json): breaks 0.153, 0.390,
  # 1.055, 19.8 Hz; b = -3.71, 7.39, 4.46, 1.56, -0.04 (ASD ~ f^-b); rms log10 error
  # 0.121 (a factor 1.32) against the data points.
  broken_power_law:
    fit_band_hz: [0.1, 30.0]                    # [Hz] band of the fit
    initial_breaks_hz: [0.15, 0.35, 1.0, 10.0]  # [Hz] start values, read off the data
    # Microseism peak at 0.15 Hz, steep fall to ~0.35 Hz, a shoulder to ~1 Hz, then
    # ~f^-1.5 to the flattening of the data above ~10-20 Hz (from a log-log plot).
    # A fifth break (splitting the 0.4-1 Hz shoulder) lowers the error by < 2 %.
    # Outside the fit band the end power laws continue: below 0.1 Hz this model falls
    # (f^3.7) where the data keep rising, above 30 Hz it stays near 1e-13.

synthesis:
  # Streaming Gaussian noise by overlap-add of FFT-synthesised segments (NoiseGenerator).
  segment_duration_s: 256.0   # [s] segment length; frequency grid 1/256 s = 3.9 mHz
  f_min_hz: null              # [Hz] optional: nothing synthesised below (null = all bins)
