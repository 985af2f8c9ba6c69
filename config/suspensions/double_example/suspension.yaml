# EXAMPLE (this suite's own): a double suspension of an aLIGO-size 40 kg optic hung from
# a 20 kg steel upper mass, of the kind used for a heavy auxiliary optic or a test stand
# (not a production LIGO suspension). Stages UM (upper mass, OSEMs) and TM (the optic).
# Every number below is either a source's, a material constant with its source, or a
# design choice with its reason. Frames and conventions as config/quad_aligo.yaml.
suspension:
  name: double example (20 kg + 40 kg)
  gravity_m_s2: 9.81            # m/s^2, standard gravity (as the quad's 2005 model)
  loss:
    mechanical_q: 1.0e5         # structural Q of every mode; design choice: steel wires throughout,
                                #   a decade below the quad's silica Q ~ 1e6 (Strain & Shapiro 2012 Sec. II)
    model: modal

  stages:
    - name: UM                  # upper mass: steel block 0.12 x 0.36 x 0.06 m (design choice)
      mass_kg: 20.35            # kg = 7850 kg/m^3 (carbon steel, handbook) x 0.12 x 0.36 x 0.06 m^3
      size_m: [0.12, 0.36, 0.06]  # m, outer edges x, y, z (the OSEM positions are checked against them)
      inertia_kg_m2:            # uniform box, I_xx = m (y^2 + z^2) / 12 etc.
        xx: 0.2259              # kg m^2, roll
        yy: 0.03053             # kg m^2, pitch
        zz: 0.2442              # kg m^2, yaw
        xy: 0.0008              # kg m^2, ASSUMPTION: ~1 % of sqrt(Ixx Iyy), as the quad's config, so that
                                #   the robustness test's product-of-inertia factor acts on something
    - name: TM                  # the optic: the aLIGO test mass (quad-parameters.md, stage 3 / TM)
      mass_kg: 39.6             # kg, quad-parameters.md (silica cylinder r 0.17 m, t 0.2 m)
      inertia_kg_m2:
        xx: 0.5722              # kg m^2, quad-parameters.md, m r^2 / 2
        yy: 0.4181              # kg m^2, quad-parameters.md, m (r^2/4 + t^2/12)
        zz: 0.4181              # kg m^2, quad-parameters.md
        xy: 0.0049              # kg m^2, ASSUMPTION as config/quad_aligo.yaml's L3 (1 % of sqrt(Ixx Iyy))

  wire_sets:
    - name: SP-UM               # two steel wires from the top blades to UM (the quad's top set)
      upper: SP
      lower: UM
      count: 2
      length_m: 0.445           # m, quad-parameters.md (ln)
      radius_m: 5.4e-4          # m, quad-parameters.md (rn): 294 N per wire here, 320 MPa
      youngs_modulus_pa: 2.2e11 # Pa, steel, quad-parameters.md
      upper_points_m: [[0.0, 0.25, 0.0], [0.0, -0.25, 0.0]]      # y = +-0.25 m (quad's nn0)
      lower_points_m: [[0.0, 0.09, 0.001], [0.0, -0.09, 0.001]]  # y = +-0.09 m, 1 mm above the UM c.o.m. (quad's nn1, dm)
      blades:
        tips: [[0], [1]]
        uncoupled_frequency_hz: 2.33  # Hz, quad-parameters.md (ufcn)
    - name: UM-TM               # four steel wires from the UM blades to the optic's sides
      upper: UM
      lower: TM
      count: 4
      length_m: 0.50            # m, design choice (a ~0.7 Hz pendulum of the optic)
      radius_m: 3.1e-4          # m, quad-parameters.md's PUM wires (r2): 97 N per wire, 320 MPa
      youngs_modulus_pa: 2.2e11 # Pa, steel, quad-parameters.md
      upper_points_m: [[0.010, 0.17, -0.001], [-0.010, 0.17, -0.001],
                       [0.010, -0.17, -0.001], [-0.010, -0.17, -0.001]]   # 1 mm below the UM c.o.m.
      lower_points_m: [[0.010, 0.17, 0.001], [-0.010, 0.17, 0.001],
                       [0.010, -0.17, 0.001], [-0.010, -0.17, 0.001]]     # on the optic's sides (r 0.17 m), 1 mm above
      blades:
        tips: [[0, 1], [2, 3]]
        uncoupled_frequency_hz: 2.48  # Hz, quad-parameters.md (ufc1)

  # The OSEM layout of UM (quad-style names F1 F2 F3 LF RT SD).
  osems: osems.yaml

  control:
    # Modes at or above this frequency are not damped: above every mode here (highest
    # 6.95 Hz): both wire sets hang from blades, so no stiff wire-stretch mode is left
    # out of the damped band (the quad's two highest are its fibres').
    damped_below_hz: 10.0       # Hz, design choice (see above)
    # Noise requirement of the optic (TM) at 10 Hz. Design choice of this example (no
    # public requirement is used): with two isolation stages fewer than the quad, its
    # Table I is 1e6 (L) and 1e4 (T, V) / 1e5 (angles) out of reach; with these every
    # multi-mode law settles in 7-20 s (quad-design bundle --json). A lab puts its own
    # requirement here.
    noise_limits_at_10hz:
      L: 1.0e-14                # m/sqrt(Hz), design choice (see above)
      T: 1.0e-13                # m/sqrt(Hz), design choice
      V: 1.0e-13                # m/sqrt(Hz), design choice
      R: 1.0e-12                # rad/sqrt(Hz), design choice
      P: 1.0e-12                # rad/sqrt(Hz), design choice
      Y: 1.0e-12                # rad/sqrt(Hz), design choice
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
      band_hz: [0.1, 10.0]      # Hz; design choice: all 12 modes (0.28-6.95 Hz) are damped and
                                #   the quad's 5 Hz edge would leave out UM.R (6.87 Hz) and UM.P
                                #   (6.95 Hz, -0.2 dB at this edge); 10 Hz is damped_below_hz
                                #   above. Damped levels move < 1 % against the 5 Hz band
      settle_rms_m: 2.4e-7      # m; 2.5x (the quad's margin, suite_params.yaml) the largest damped
                                #   level measured: max OSEM BLRMS 7.9-9.5e-8 m at 60-80 s over the
                                #   seven laws (modal the largest; damping gains at 30-40 s:
                                #   6.9-8.6e-8 m); 13x below the undamped level (law off:
                                #   3.2e-6 m). Close to the quad's 2.5e-7 m: a 20 kg top mass
                                #   under the same OSEM noise and ground motion
      trip_rms_m: 5.0e-4        # m; the quad's value, re-checked: bounded above by the BOSEM's
                                #   ~0.7 mm linear range (Carbone et al., CQG 29 115005 (2012);
                                #   5e-4 m rms is 7e-4 m peak of a sinusoid), and 5x the largest
                                #   motion measured in normal running (9.5e-5 m watchdog BLRMS
                                #   in the modal and hybrid switches' start-up transients, every
                                #   law scheduled in the damping gain state; the kick alone:
                                #   4.9e-6 m, modal law)

  perturbation:                 # the paper's test (Secs. V, VI.A) on this suspension's planes
    attachment_planes:
      - {wire_set: UM-TM, end: upper}
      - {wire_set: UM-TM, end: lower}
    z_offset_m: 1.0e-3          # m, uniform in [-1, +1] mm (paper)
    inertia_factor: [0.95, 1.05]  # roll and pitch moments (paper)
    product_factor: [0.5, 1.5]    # pitch-roll product of inertia (paper)
    stages: [UM, TM]
