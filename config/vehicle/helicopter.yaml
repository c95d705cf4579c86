# The scenario vehicle (section III-A of the paper) with what makes its plans flyable:
# limits (kept by a penalty that is zero inside them; a scenario's bounds narrow them to
# hard rows) and shaping weights (config/README.md).
vehicle:
  name: scenario-helicopter
  mass: 1.0                     # m (kg)
  inertia: [0.05, 0.07, 0.05]   # diag(I1, I2, I3) (kg m^2); three rows also accepted
  d_t: 0.2                      # main rotor to centre of mass (m)
  d_r: 0.4                      # rear rotor to centre of mass (m)
  gravity: 9.8                  # g (m/s^2)
  bounds:
    u_c: [0.0, 39.2]            # collective, 0 <= u_c <= 4 m g (N)
    u_psi_max: 2.0              # |u_psi| (N)
    alpha_p_max: 0.5            # |alpha_p| (rad)
    alpha_r_max: 0.5            # |alpha_r| (rad)
  limits:                       # the flight envelope of every plan (0 or absent: none)
    tilt_max: 0.6109            # body z from world z (rad): 35 deg
    speed_max: 55.0             # |p_{k+1} - p_k| / h (m/s), inside the 60 m/s the daemon accepts
    Omega_max: 5.0              # |Omega| (rad/s)
  shaping:                      # cost weights a scenario inherits unless it sets them
    w_du: 1.0                   # control rate: no zig-zag of u_psi between knots
    w_sideslip: 0.1             # the nose along the flight path
  body:
    spheres:                    # body-frame spheres for clearance; together they cover the hull
      - {center: [0.1, 0.0, 0.0], radius: 0.45}
      - {center: [-0.3, 0.0, 0.0], radius: 0.3}
      - {center: [-0.55, 0.0, 0.0], radius: 0.22}
    hull:                       # body-frame convex hull vertices (m): cabin box and tail
      - [0.4, 0.2, 0.15]
      - [0.4, -0.2, 0.15]
      - [0.4, 0.2, -0.15]
      - [0.4, -0.2, -0.15]
      - [-0.25, 0.2, 0.15]
      - [-0.25, -0.2, 0.15]
      - [-0.25, 0.2, -0.15]
      - [-0.25, -0.2, -0.15]
      - [-0.7, 0.08, 0.1]
      - [-0.7, -0.08, 0.1]
      - [-0.7, 0.08, -0.1]
      - [-0.7, -0.08, -0.1]
