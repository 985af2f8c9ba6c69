# OSEM layout of the double example's upper mass UM (0.12 x 0.36 x 0.06 m, 20.35 kg),
# the quad's arrangement and names (config/quad_osems.yaml): F1 F2 F3 on the front face
# (longitudinal, pitch, yaw), LF RT on top (vertical, roll), SD on the side (transverse).
# Positions [m] from the UM centre of mass in its body frame, axes unit vectors. Each
# sensor about one radius of gyration from its axis (Strain & Shapiro 2012 Sec. III):
# r_g,roll = sqrt(0.2259 / 20.35) = 0.105 m, r_g,yaw = 0.110 m; r_g,pitch = 0.039 m does
# not fit the 0.06 m high face, so F1 .. F3 sit 0.025 m above / below the centre.
stage: UM

osems:
  F1:
    position_m: [0.060, 0.000, 0.025]     # front face (x = 0.12/2), centre line, 25 mm up
    axis: [1.0, 0.0, 0.0]                  # L and pitch
  F2:
    position_m: [0.060, 0.110, -0.025]    # front face, left: +r_g,yaw, 25 mm down
    axis: [1.0, 0.0, 0.0]
  F3:
    position_m: [0.060, -0.110, -0.025]   # front face, right
    axis: [1.0, 0.0, 0.0]
  LF:
    position_m: [0.000, 0.105, 0.030]     # top face (z = 0.06/2), left: +r_g,roll
    axis: [0.0, 0.0, 1.0]                  # V and roll
  RT:
    position_m: [0.000, -0.105, 0.030]    # top face, right
    axis: [0.0, 0.0, 1.0]
  SD:
    position_m: [0.000, 0.180, 0.000]     # side face (y = 0.36/2), centred
    axis: [0.0, 1.0, 0.0]                  # T only

errors:
  sensing: null
  actuation: null
