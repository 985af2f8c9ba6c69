# Top-mass (M0) OSEM geometry of the aLIGO quad: positions and sensing axes of the six
# co-located shadow sensors / coil actuators. Read by quad_plant_sim.osem.load_osem_geometry.
#
# Frame: body frame of M0 at equilibrium, origin at the M0 centre of mass, world axes
# x (along the beam, L), y (transverse, T), z (up, V). Positions in m, axes are unit
# vectors (dimensionless): the reading of an OSEM is the displacement of the top mass at
# its position, projected on its axis (positive when the mass moves along +axis).
#
# Placement follows Strain & Shapiro (2012), Sec. III: three sensors on the front face
# (x, pitch, yaw), one on a side (y), two on top (z, roll), each offset from the relevant
# symmetry axis by about one radius of gyration r_g = sqrt(I / m). Production positions
# are not public in our parameter set (quad-parameters.md), so they are derived here:
#
#   M0 mass m = 22.11 kg; Ix (roll) = 0.4558, Iy (pitch) = 0.0712, Iz (yaw) = 0.4547 kg m^2
#   (quad-parameters.md, aLIGO quad design model of May 2005)
#   r_g,roll  = sqrt(0.4558 / 22.11) = 0.1436 m
#   r_g,pitch = sqrt(0.0712 / 22.11) = 0.0567 m
#   r_g,yaw   = sqrt(0.4547 / 22.11) = 0.1434 m
#
# The faces are those of the uniform box with the same mass and inertias (an assumption,
# used only to put the sensors on a surface; the sensing matrix does not depend on the
# coordinate along a sensor's own axis):
#   dx = sqrt(6 (Iy + Iz - Ix) / m) = 0.1379 m, dy = sqrt(6 (Ix + Iz - Iy) / m) = 0.4772 m,
#   dz = sqrt(6 (Ix + Iy - Iz) / m) = 0.1401 m; so faces at x = +-0.0690, y = +-0.2386,
#   z = +-0.0700 m. r_g,pitch and r_g,yaw fit inside the front face (0.477 m x 0.140 m).
#
# Front-face triangle: F1 on the vertical centre line one r_g,pitch above the centre,
# F2 and F3 one r_g,pitch below it and one r_g,yaw either side, so that
#   pitch = (F1 - (F2 + F3) / 2) / (2 r_g,pitch) and yaw = (F3 - F2) / (2 r_g,yaw).
# Top pair: LF and RT one r_g,roll either side of the roll (x) axis, on the y axis:
#   roll = (LF - RT) / (2 r_g,roll), vertical = (LF + RT) / 2.
# Side: SD at the centre of the +y face, on the x and z axes, so it reads y only.

stage: M0

osems:
  F1:
    position_m: [0.0690, 0.0000, 0.0567]    # x: front face (dx/2); z: +r_g,pitch
    axis: [1.0, 0.0, 0.0]                    # senses x (L); with z offset also pitch
  F2:
    position_m: [0.0690, 0.1434, -0.0567]   # y: +r_g,yaw (left); z: -r_g,pitch
    axis: [1.0, 0.0, 0.0]
  F3:
    position_m: [0.0690, -0.1434, -0.0567]  # y: -r_g,yaw (right); z: -r_g,pitch
    axis: [1.0, 0.0, 0.0]
  LF:
    position_m: [0.0000, 0.1436, 0.0700]    # top face (dz/2); y: +r_g,roll (left)
    axis: [0.0, 0.0, 1.0]                    # senses z (V); with y offset also roll
  RT:
    position_m: [0.0000, -0.1436, 0.0700]   # top face; y: -r_g,roll (right)
    axis: [0.0, 0.0, 1.0]
  SD:
    position_m: [0.0000, 0.2386, 0.0000]    # side face (dy/2), centred in x and z
    axis: [0.0, 1.0, 0.0]                    # senses y (T) only

# Where the OSEM bodies are: on the suspension cage, which is rigid and moves with the
# suspension point. Vector from the suspension point to the M0 centre of mass [m]
# (quad-parameters.md: suspension point to M0 c.o.m. spacing 0.4162 m). The simulator
# uses it to express the cage motion at M0 for the relative (cage-referenced) reading.
suspension_point_to_com_m: [0.0, 0.0, -0.4162]

# Errors of the controller's matrices for robustness studies (the plant keeps the true
# geometry above). Each is null (none), a 6 x 6 list of dimensionless numbers E, or
# {uniform_peak: p, seed: s}: E uniform in [-p, p] in all 36 elements from the seed, the
# paper's test with p = 0.1 (Strain & Shapiro 2012, Secs. V and VI.A).
# Sensing matrix = inv(T) @ (I + E_sensing); actuation matrix = (I + E_actuation) @ inv(T^T).
errors:
  sensing: null
  actuation: null
