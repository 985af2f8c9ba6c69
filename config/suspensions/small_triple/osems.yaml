# OSEM layout of the small triple example's top mass M1 (0.10 x 0.16 x 0.07 m, 3.02 kg),
# aLIGO small-triple names: T1 T2 T3 on the top face (vertical, pitch, roll), LF RT on
# the front face (longitudinal, yaw), SD on the side (transverse). Positions [m] from the
# M1 centre of mass in its body frame, axes unit vectors (see config/quad_osems.yaml).
# Each sensor is as far from its symmetry axis as the face allows (about a radius of
# gyration, Strain & Shapiro 2012 Sec. III; r_g,pitch = sqrt(Iyy/m) = 0.035 m,
# r_g,roll = 0.050 m, r_g,yaw = 0.054 m). The suite's topics carry these six in this order.
stage: M1

osems:
  T1:
    position_m: [0.035, 0.000, 0.035]     # top face (z = 0.07/2), front centre: +r_g,pitch in x
    axis: [0.0, 0.0, 1.0]                  # vertical: V and pitch
  T2:
    position_m: [-0.035, 0.050, 0.035]    # top face, back left: -r_g,pitch in x, +r_g,roll in y
    axis: [0.0, 0.0, 1.0]                  # vertical: V, pitch and roll
  T3:
    position_m: [-0.035, -0.050, 0.035]   # top face, back right
    axis: [0.0, 0.0, 1.0]
  LF:
    position_m: [0.050, 0.054, 0.000]     # front face (x = 0.10/2), left: +r_g,yaw in y
    axis: [1.0, 0.0, 0.0]                  # longitudinal: L and yaw
  RT:
    position_m: [0.050, -0.054, 0.000]    # front face, right
    axis: [1.0, 0.0, 0.0]
  SD:
    position_m: [0.000, 0.080, 0.000]     # side face (y = 0.16/2), centred
    axis: [0.0, 1.0, 0.0]                  # transverse only

# suspension_point_to_com_m: not given; the suite takes it from the model.

errors:
  sensing: null
  actuation: null
