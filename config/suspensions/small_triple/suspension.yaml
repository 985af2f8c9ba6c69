# EXAMPLE (this suite's own): a small triple suspension of about 3 kg per stage, of the
# kind that holds an auxiliary optic on a HAM table (the aLIGO HSTS is the type; these
# are NOT its production numbers, which this repository does not hold). Stages M1 (top,
# OSEMs), M2 (intermediate), M3 (optic), LIGO's triple naming. Every number below is
# either a material constant with its source or a design choice with its reason.
# Frames and conventions as config/quad_aligo.yaml: x along the beam (L), y transverse
# (T), z up (V); points [x, y, z] in m in the frame of the body they attach to, origin at
# its centre of mass (SP: the suspension-point origin, midway between the top blade tips).
suspension:
  name: small triple example (3 kg stages)
  gravity_m_s2: 9.81            # m/s^2, standard gravity (as the quad's 2005 model)
  loss:
    mechanical_q: 1.0e5         # structural Q of every mode; design choice: metal stages and steel
                                #   wires, a decade below the quad's silica Q ~ 1e6 (Strain & Shapiro 2012 Sec. II)
    model: modal

  stages:
    - name: M1                  # top mass: aluminium block 0.10 x 0.16 x 0.07 m (design choice)
      mass_kg: 3.02             # kg = 2700 kg/m^3 (aluminium, CRC handbook) x 0.10 x 0.16 x 0.07 m^3
      size_m: [0.10, 0.16, 0.07]  # m, outer edges x, y, z (the OSEM positions are checked against them)
      inertia_kg_m2:            # uniform box, I_xx = m (y^2 + z^2) / 12 etc.
        xx: 7.676e-3            # kg m^2, roll
        yy: 3.750e-3            # kg m^2, pitch
        zz: 8.960e-3            # kg m^2, yaw
        xy: 5.4e-5              # kg m^2, ASSUMPTION: 1 % of sqrt(Ixx Iyy), as the quad's config, so that
                                #   the robustness test's product-of-inertia factor acts on something
    - name: M2                  # intermediate mass: the same block (design choice)
      mass_kg: 3.02             # kg, as M1
      size_m: [0.10, 0.16, 0.07]  # m, as M1
      inertia_kg_m2:
        xx: 7.676e-3            # kg m^2, as M1
        yy: 3.750e-3            # kg m^2, as M1
        zz: 8.960e-3            # kg m^2, as M1
        xy: 5.4e-5              # kg m^2, ASSUMPTION as for M1
    - name: M3                  # optic: fused-silica cylinder, radius 0.075 m, thickness 0.075 m, axis along x
      mass_kg: 2.918            # kg = 2202 kg/m^3 (fused silica, Corning 7980 data sheet) x pi 0.075^2 x 0.075 m^3
      size_m: [0.075, 0.15, 0.15]  # m, thickness x diameter x diameter
      inertia_kg_m2:
        xx: 8.207e-3            # kg m^2, m r^2 / 2 (about the cylinder axis, roll)
        yy: 5.471e-3            # kg m^2, m (r^2/4 + t^2/12) (pitch)
        zz: 5.471e-3            # kg m^2, m (r^2/4 + t^2/12) (yaw)
        xy: 6.7e-5              # kg m^2, ASSUMPTION as for M1 (1 % of sqrt(Ixx Iyy))

  wire_sets:
    - name: SP-M1               # two steel wires from the top blades (on the structure) to M1
      upper: SP
      lower: M1
      count: 2
      length_m: 0.25            # m, design choice (a ~1 Hz pendulum for the whole chain)
      radius_m: 2.0e-4          # m, design choice: 44 N per wire, 350 MPa, ~1/6 of music wire's ~2 GPa strength
      youngs_modulus_pa: 2.1e11 # Pa, carbon steel (music wire), handbook value
      # wider at the top than at M1, as the quad's top set: it gives roll and yaw stiffness
      upper_points_m: [[0.0, 0.10, 0.0], [0.0, -0.10, 0.0]]
      lower_points_m: [[0.0, 0.05, 0.002], [0.0, -0.05, 0.002]]   # 2 mm above the M1 c.o.m. (design choice)
      blades:
        tips: [[0], [1]]
        uncoupled_frequency_hz: 2.0   # Hz, design choice (vertical isolation, as the quad's 2.3 Hz)
    - name: M1-M2               # four steel wires from the M1 blades to M2
      upper: M1
      lower: M2
      count: 4
      length_m: 0.25            # m, design choice
      radius_m: 1.4e-4          # m, design choice: 15 N per wire, 240 MPa
      youngs_modulus_pa: 2.1e11 # Pa, carbon steel, handbook value
      upper_points_m: [[0.003, 0.06, -0.002], [-0.003, 0.06, -0.002],
                       [0.003, -0.06, -0.002], [-0.003, -0.06, -0.002]]   # 2 mm below the M1 c.o.m.
      lower_points_m: [[0.003, 0.04, 0.002], [-0.003, 0.04, 0.002],
                       [0.003, -0.04, 0.002], [-0.003, -0.04, 0.002]]     # 2 mm above the M2 c.o.m.
      blades:
        tips: [[0, 1], [2, 3]]
        uncoupled_frequency_hz: 2.5   # Hz, design choice
    - name: M2-M3               # four steel wires from M2 to the sides of the optic (no blades)
      upper: M2
      lower: M3
      count: 4
      length_m: 0.30            # m, design choice
      radius_m: 1.0e-4          # m, design choice: 7.2 N per wire, 230 MPa
      youngs_modulus_pa: 2.1e11 # Pa, carbon steel, handbook value
      upper_points_m: [[0.005, 0.05, -0.002], [-0.005, 0.05, -0.002],
                       [0.005, -0.05, -0.002], [-0.005, -0.05, -0.002]]   # 2 mm below the M2 c.o.m.
      lower_points_m: [[0.005, 0.075, 0.002], [-0.005, 0.075, 0.002],
                       [0.005, -0.075, 0.002], [-0.005, -0.075, 0.002]]   # on the optic's sides, 2 mm above its c.o.m.

  # The OSEM layout of M1, aLIGO small-triple style names (T1 T2 T3 LF RT SD).
  osems: osems.yaml

  control:
    # Modes at or above this frequency are not damped: between the 16th mode (6.30 Hz)
    # and the 17th (38.7 Hz); the two highest, bounce and roll of the optic on its wires,
    # are left undamped as the paper leaves the quad's two highest (Sec. II).
    damped_below_hz: 10.0       # Hz, design choice (see above)
    # Noise requirement of the optic (M3) at 10 Hz. Design choice of this example (no
    # public requirement is used): looser than the quad's Table I by 1e4 (L), 1e2 (T, V)
    # and 1e3 (angles), what two isolation stages fewer and a 13x lighter optic allow;
    # with these every multi-mode law settles in 10-25 s (quad-design bundle --json).
    # A lab puts its own requirement here.
    noise_limits_at_10hz:
      L: 1.0e-16                # m/sqrt(Hz), design choice (see above)
      T: 1.0e-15                # m/sqrt(Hz), design choice
      V: 1.0e-15                # m/sqrt(Hz), design choice
      R: 1.0e-14                # rad/sqrt(Hz), design choice
      P: 1.0e-14                # rad/sqrt(Hz), design choice
      Y: 1.0e-14                # rad/sqrt(Hz), design choice
    designs: bundle             # the design bundle beside this file (quad-design bundle wrote it)
    # The supervisor's thresholds for this suspension (quad_damping.supervisor
    # SupervisorConfig names; docs/suspensions.md "Supervisor thresholds per suspension").
    # Measured offline with quad_damping.design.closedloop.simulate (the lockstep
    # bring-up's code path): 80 s at 256 Hz, seed 0, ground motion and OSEM noise on, a
    # 1e-3 N s kick in L at 5 s, gain state damping then damped at 40 s, every law of the
    # bundle; BLRMS as the supervisor computes it (band below, order 4, 2 s average; the
    # watchdog's 0.25 s). Settings not given here are the shipped ones
    # (config/suite_params.yaml): hold times, saturation fraction and grace belong to the
    # damping node's ramps and limit, which are the quad's too.
    supervisor:
      band_hz: [0.1, 10.0]      # Hz; design choice: the 16 damped modes lie at 0.62-6.30 Hz and
                                #   the quad's 5 Hz edge would leave out M2.P (6.30 Hz); 10 Hz is
                                #   damped_below_hz above, and the two undamped modes (38.7,
                                #   47.4 Hz) are >= 47 dB down at order 4. Damped levels move
                                #   < 1 % against the 5 Hz band (same measurement)
      settle_rms_m: 1.3e-7      # m; 2.5x (the quad's margin, suite_params.yaml) the largest damped
                                #   level measured: max OSEM BLRMS 4.8-5.2e-8 m at 60-80 s over the
                                #   seven laws (damping gains at 30-40 s: 4.2-5.4e-8 m); 100x
                                #   below the undamped level (law off: 1.3e-5 m). The quad's
                                #   2.5e-7 m would call DAMPED at 5x the damped level
      trip_rms_m: 5.0e-4        # m; the quad's value, re-checked: bounded above by the BOSEM's
                                #   ~0.7 mm linear range (Carbone et al., CQG 29 115005 (2012);
                                #   5e-4 m rms is 7e-4 m peak of a sinusoid), and 30x the largest
                                #   motion measured in normal running (1.65e-5 m watchdog BLRMS
                                #   after the kick, modal law; the every-law bring-up's peak
                                #   2 s BLRMS 1.3e-5 m, test/test_ros_suspension_laws.py)

  perturbation:                 # the paper's test (Secs. V, VI.A) on this suspension's planes
    attachment_planes:
      - {wire_set: M1-M2, end: upper}
      - {wire_set: M2-M3, end: upper}
      - {wire_set: M2-M3, end: lower}
    z_offset_m: 1.0e-3          # m, uniform in [-1, +1] mm (paper)
    inertia_factor: [0.95, 1.05]  # roll and pitch moments (paper)
    product_factor: [0.5, 1.5]    # pitch-roll product of inertia (paper)
    stages: [M1, M2, M3]
