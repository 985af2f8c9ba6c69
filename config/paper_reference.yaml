# What the paper reports, in one place: the numbers `quad-design report` compares the
# suite against (quad_damping.report). Paper = K. A. Strain and B. N. Shapiro, "Damping and
# local control of mirror suspensions for laser interferometric gravitational wave
# detectors", Rev. Sci. Instrum. 83, 044501 (2012); section / table / figure on each line.
# SI units: Hz, s, m/sqrt(Hz), rad/sqrt(Hz), kg/s; counts are plain integers.
paper_reference:
  # Table I: test-mass noise ASD limits at 10 Hz, each falling as 1/f^2 from 10 to 30 Hz.
  # Roll has no limit of its own (Table I caption: it couples into x mechanically).
  table_I:
    limits_at_10hz:
      L: 1.0e-20                 # m/sqrt(Hz), Table I (x)
      T: 1.0e-17                 # m/sqrt(Hz), Table I (y)
      V: 1.0e-17                 # m/sqrt(Hz), Table I (z)
      Y: 1.0e-17                 # rad/sqrt(Hz), Table I (yaw)
      P: 1.0e-17                 # rad/sqrt(Hz), Table I (pitch)
    band_hz: [10.0, 30.0]        # Hz, Table I caption: limits fall as 1/f^2 over this band
    slope: -2                    # exponent of f in the band, Table I caption

  plant:
    lowest_x_mode_hz: 0.41       # Hz, Sec. II ("from the lowest x mode at 0.41 Hz")
    highest_roll_mode_hz: 13.0   # Hz, Sec. II ("to the highest roll mode near 13 Hz")
    n_modes: 24                  # count, Sec. II (24 rigid-body modes, 6 DOF x 4 stages)
    modes_below_5hz: 22          # count, Sec. II ("the 22 rigid-body modes that require to be
                                 #   damped were arranged to lie below ~5 Hz")
    damped_band_hz: 5.0          # Hz, the "~5 Hz" of that sentence (upper edge of the count)
    undamped_bounce_hz: 9.0      # Hz, Sec. II ("vertical bounce (9 Hz mode)"), not damped
    undamped_roll_hz: 15.0       # Hz, Sec. II ("roll (15 Hz mode) of the lowest stage"); the
                                 #   same section says "near 13 Hz" for the highest roll mode
    decay_time_goal_s: 10.0      # s, Sec. II: 1/e damping time no more than about 10 s

  velocity_damping:              # Fig. 7 / Sec. VI: pure velocity damping at stage 1, 4 x modes
    settling_time_s: 18.0        # s, shortest settling to 2 % (Fig. 7 caption)
    decay_time_s: 4.5            # s, shortest 1/e decay constant (Sec. VI)
    damping_kg_per_s: 55.0       # kg/s, damping strength at that optimum (Fig. 7 caption)

  multimode:                     # Sec. VI, yaw, production-series model
    table_II_settling_time_s:    # s, Table II: 2 % settling after a unit impulse at the sensor
      simple: 43.0               #   input, observed at the test mass
      truncated: 42.0
      interrupted: 36.0
      resonant: 41.0
    interrupted_quicker_pct: 15.0   # %, Table II caption: "~15 % quicker than the mean of the others"
    interrupted_decay_time_s: 9.0   # s, Sec. VI: "shortest 1/e time of about 9 s"
    all_meet_noise_limit: true      # Fig. 9: all four laws meet the 10 Hz requirement (yaw)
    x_floor_s: 20.0                 # s, Sec. VI: for x, multi-mode damping time "could not be
                                    #   reduced below about 20 s" without losing phase margin

  modal:                         # Sec. V, x DOF
    R_opt_x: 0.06                # dimensionless in the paper's (unstated) normalisation, Fig. 4
    J_at_optimum_below: 1.0      # Sec. V.B: "the total cost is less than 1"
    x_noise_limit_met: true      # Fig. 5 / Sec. V.B: both requirements met at R = 0.06

  robustness:                    # Secs. V and VI.A, 100 uniform random trials each
    trials: 100                  # count
    parameter_variation:         # unstable trials (count of `trials`)
      modal: 16                  # Sec. V / Fig. 6 caption: "16% of the cases are unstable"
      multimode: 0               # Sec. VI.A: "all of which remained stable"
    sensing_errors:              # +-10 % peak uniform errors in all 36 sensing elements
      modal: 0                   # Sec. V: "Modal control proved robust against 10% peak ..."
      multimode: 0               # Sec. VI.A: "proved stable against ... 10% peak"

  conclusions:                   # Sec. VII (and Sec. VI's end), qualitative
    x_modal_faster: true         # "in the most important x direction ... the modal approach
                                 #   produces faster settling"
    multimode_more_robust: true  # "the multi-mode method is more tolerant to variation in
                                 #   suspension parameters"

  # Not the paper's: the 24 modes of the public May-2005 aLIGO quad parameter set that the
  # suite's config/quad_aligo.yaml reproduces (/work/shared/reference/quad-parameters.md,
  # "Reference: the 24 mode frequencies of this parameter set"), in Hz, per symmetry family.
  reference_modes_2005_hz:
    L/P: [0.3256, 0.4398, 0.9848, 1.1911, 1.5051, 1.9781, 2.9862, 3.3892]
    T/R: [0.4671, 0.7594, 1.0485, 2.1009, 2.6286, 3.2905, 5.5511, 12.4667]
    Y: [0.5903, 1.3357, 2.3834, 3.0133]
    V: [0.6712, 2.5072, 4.2331, 8.7621]
