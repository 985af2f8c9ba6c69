# EXAMPLE: a triple suspension built from the aLIGO quad config by removing the test
# mass (L3) and its fibres, with no code change (issue 2: "removing a stage from the
# config builds and gives 18 modes"). Not a real aLIGO triple (those have their own
# parameter sets); all numbers and sources as in quad_aligo.yaml.
# aLIGO quadruple suspension, public May 2005 design parameter set.
# Source of every number unless noted: N. Robertson's printout of M. Barton's model
# ssmake4pv2eMB2 with inputs of quadopt.m v14 (public in ANUCentreGravitationalPhysics/
# ANU-LIGO sus/quad/ and .../Torpedo), as transcribed in shared/reference/quad-parameters.md.
# Frames: x along the beam (L), y transverse (T), z up (V); each point is [x, y, z] in m
# in the frame of the body it attaches to, origin at that body's centre of mass (for SP:
# the suspension-point origin, midway between the two top blade tips).
suspension:
  name: triple example (aLIGO quad 2005 without L3)
  gravity_m_s2: 9.81            # m/s^2, value of the 2005 model (quadopt.m g)
  loss:
    mechanical_q: 1.0e6         # structural Q of every mode; Strain & Shapiro 2012 Sec. II ("perhaps Q ~ 1e6")
    # viscous equivalent: 'modal' = Q exactly per mode (dense C; see docs/model.md),
    # 'rayleigh' = C = a M + b K (Q at the lowest and highest modes, exact roll-off)
    model: modal

  stages:
    - name: M0                  # top mass (stage N)
      mass_kg: 22.11            # kg, mn
      inertia_kg_m2:
        xx: 0.4558              # kg m^2, Inx (roll)
        yy: 0.0712              # kg m^2, Iny (pitch)
        zz: 0.4547              # kg m^2, Inz (yaw)
        # ASSUMPTION: the 2005 set is perfectly balanced (no products of inertia). The
        # robustness test needs a non-zero pitch-roll product, so a small one is put here:
        # 1 % of sqrt(Ixx Iyy), rounded; tensor element I_xy in kg m^2.
        xy: 0.0018              # kg m^2, ASSUMPTION (see above)
    - name: L1                  # upper intermediate mass (UIM, stage 1)
      mass_kg: 22.011           # kg, m1
      inertia_kg_m2:
        xx: 0.5174              # kg m^2, I1x
        yy: 0.0598              # kg m^2, I1y
        zz: 0.5205              # kg m^2, I1z
        xy: 0.0018              # kg m^2, ASSUMPTION as for M0 (1 % of sqrt(Ixx Iyy))
    - name: L2                  # penultimate mass (PUM, stage 2), silica cylinder r 0.17 m, t 0.2 m
      mass_kg: 39.6             # kg, m2
      inertia_kg_m2:
        xx: 0.5722              # kg m^2, I2x = m r^2 / 2
        yy: 0.4181              # kg m^2, I2y = m (r^2/4 + t^2/12)
        zz: 0.4181              # kg m^2, I2z
        xy: 0.0049              # kg m^2, ASSUMPTION as for M0 (1 % of sqrt(Ixx Iyy))

  wire_sets:
    - name: SP-M0               # two wires from the top blades (on the structure) to M0
      upper: SP
      lower: M0
      count: 2                  # nwn
      length_m: 0.445           # m, ln
      radius_m: 540.0e-6        # m, rn
      youngs_modulus_pa: 2.2e11 # Pa, steel (Y1)
      # y = +-nn0 = 0.25 m at the structure; lower ends at y = +-nn1 = 0.09 m,
      # dm = 0.001 m above the M0 c.o.m.; sn = 0 (wires in the x = 0 plane)
      upper_points_m: [[0.0, 0.25, 0.0], [0.0, -0.25, 0.0]]
      lower_points_m: [[0.0, 0.09, 0.001], [0.0, -0.09, 0.001]]
      blades:
        tips: [[0], [1]]        # one blade per side, each holding one wire
        uncoupled_frequency_hz: 2.33   # Hz, ufcn; k = m_M0 (2 pi f)^2 / 2 per blade
    - name: M0-L1               # four wires from the M0 blades to the UIM
      upper: M0
      lower: L1
      count: 4                  # nw1
      length_m: 0.3085          # m, l1
      radius_m: 350.0e-6        # m, r1
      youngs_modulus_pa: 2.2e11 # Pa, steel
      # x = +-su = 0.003 m; y = +-n0 = 0.20 m, dn = 0.001 m below the M0 c.o.m. (upper);
      # y = +-n1 = 0.06 m, d0 = 0.001 m above the UIM c.o.m. (lower)
      upper_points_m: [[0.003, 0.20, -0.001], [-0.003, 0.20, -0.001],
                       [0.003, -0.20, -0.001], [-0.003, -0.20, -0.001]]
      lower_points_m: [[0.003, 0.06, 0.001], [-0.003, 0.06, 0.001],
                       [0.003, -0.06, 0.001], [-0.003, -0.06, 0.001]]
      blades:
        tips: [[0, 1], [2, 3]]  # one blade tip per side carries that side's pair (+-su in x)
        uncoupled_frequency_hz: 2.48   # Hz, ufc1; k = m_L1 (2 pi f)^2 / 2 per blade
    - name: L1-L2               # four wires from the UIM blades to the PUM
      upper: L1
      lower: L2
      count: 4                  # nw2
      length_m: 0.341           # m, l2
      radius_m: 310.0e-6        # m, r2
      youngs_modulus_pa: 2.2e11 # Pa, steel
      # x = +-si = 0.003 m; y = +-n2 = 0.14 m, d1 = 0.001 m below the UIM c.o.m.;
      # y = +-n3 = 0.1762 m, d2 = 0.001 m above the PUM c.o.m.
      upper_points_m: [[0.003, 0.14, -0.001], [-0.003, 0.14, -0.001],
                       [0.003, -0.14, -0.001], [-0.003, -0.14, -0.001]]
      lower_points_m: [[0.003, 0.1762, 0.001], [-0.003, 0.1762, 0.001],
                       [0.003, -0.1762, 0.001], [-0.003, -0.1762, 0.001]]
      blades:
        tips: [[0, 1], [2, 3]]
        uncoupled_frequency_hz: 1.78   # Hz, ufc2; k = m_L2 (2 pi f)^2 / 2 per blade

  # OSEM layout of the top stage (M0, the quad's top mass): the quad's file.
  osems: quad_osems.yaml

  control:
    # All 18 modes are damped (the highest is 5.10 Hz; config/modal_design_triple.yaml
    # explains why the two highest cannot be left undamped here).
    damped_below_hz: 6.0        # Hz, above every mode of this triple (highest 5.10 Hz)
    # noise limits: the quad's Table I values (the default); no design bundle is shipped
    # for this example (quad-design bundle --suspension triple_example --out DIR makes one)

  # Parameter-variation test of Strain & Shapiro 2012 (Secs. V, VI.A). The four planes
  # "most subject to assembly error": wires below the top mass (their upper ends, on
  # M0), wires below the 2nd mass (upper ends, on the UIM), top and bottom of the fibres.
  # Each plane moves as a whole (one offset per plane, i.e. the d value of that plane).
  perturbation:
    attachment_planes:
      - {wire_set: M0-L1, end: upper}
      - {wire_set: L1-L2, end: upper}
      # the fibre planes of the quad do not exist here; the lowest wires take their place
      - {wire_set: L1-L2, end: lower}
    z_offset_m: 1.0e-3          # m, uniform in [-1, +1] mm (paper)
    inertia_factor: [0.95, 1.05]  # roll (Ixx) and pitch (Iyy) moments, each its own factor (paper)
    product_factor: [0.5, 1.5]    # pitch-roll product of inertia Ixy (paper)
    stages: [M0, L1, L2]
