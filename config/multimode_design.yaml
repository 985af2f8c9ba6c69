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
    max_evaluations: 100          # per start, count
    gain_scan_points: 15          # count, coarse log scan of the gain (1e-2 .. 1e5) for the start
    start_pole_scales: [0.7, 1.0] # pole-frequency scales tried in that scan (dimensionless)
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
