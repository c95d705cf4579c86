# The paper's vehicle (section III-A), as its problems state it: the dynamics and body of
# helicopter.yaml without its limits and shaping, so scenarios A and B are the paper's
# problems (18) exactly (their costs are compared with independent solvers). Keep the two
# files' dynamics and body identical (tests/test_vehicle_config.cpp checks).
vehicle:
  name: paper-helicopter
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
