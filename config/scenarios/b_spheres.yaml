# Scenario B: A plus three spheres of radius 1.5 along the route and an
# analytic floor. With d = p_f - p_i and n = (-d_y, d_x, 0)/|(d_x, d_y)|, the centres are
# p_i + s d + o n for each (s, o) below; every knot keeps |p_k - c_j| >= min_distance.
scenario:
  name: b_spheres
  vehicle: ../vehicle/helicopter_paper.yaml
  N: 16
  h: [0.02, 0.5]
  weights: {w_u: 1.0, w_alpha: 1.0, w_T: 0.0}
  start:
    p: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
    Omega: [0.0, 0.0, 0.0]
    velocity: [0.0, 0.0, 0.0]
  goal:
    p: [10.0, 5.0, 2.0]
    orientation: full
    rpy: [0.0, 0.0, 0.0]
    Omega: [0.0, 0.0, 0.0]
    velocity: [0.0, 0.0, 0.0]
  obstacles:
    route_spheres:
      radius: 1.5
      min_distance: 2.0
      placements: [[0.25, 0.3], [0.5, -0.3], [0.75, 0.3]]
    floor:                        # z_k >= amplitude sin(fx x) cos(fy y) + offset
      amplitude: 0.5
      frequency_x: 0.5
      frequency_y: 0.4
      offset: -1.0
