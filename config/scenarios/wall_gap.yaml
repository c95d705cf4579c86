# A wall with one gap: flat ground, a 30 m wall across the flight line under a
# 20 m ceiling, and the one way through an 8 m gap 25 m off the line. Rest to rest from one
# side to the other.
#
# Why it needs the global guide: the straight line meets the wall head on, where the
# terrain rows' gradient points along the line, never sideways toward the gap; the cold
# solve and coarse-to-fine from it both fail (tests/test_guide.cpp). The guide's route
# through the gap converges. Without `initial_guess.waypoints`, the tools ask the guide.
scenario:
  name: wall_gap
  vehicle: ../vehicle/helicopter.yaml
  N: 64
  h: [0.05, 0.5]
  weights: {w_u: 1.0, w_alpha: 1.0, w_T: 0.0, w_du: 1.0, w_sideslip: 0.1}
  bounds: {tilt_max: 0.6109}       # 35 deg
  start:
    p: [5.0, 0.0, 3.0]
    rpy: [0.0, 0.0, 0.0]
  goal:
    p: [95.0, 0.0, 3.0]
    orientation: yaw
    yaw: 0.0
  ceiling: 20.0                  # below the wall's top: no way over it
  corridor: {x: [0.0, 100.0], y: [-38.0, 38.0]}
  terrain:
    wall: {length: 100.0, width: 80.0, wall_x: 50.0, height: 30.0, thickness: 4.0, gap_y: 25.0, gap_width: 8.0}
    resolution: 0.5
    z_range: [-3.0, 32.0]
    field_box: [-2.0, -40.0, -3.0, 102.0, 40.0, 24.0]
    safety_distance: 0.5         # d_s (m)
    midpoints: true
