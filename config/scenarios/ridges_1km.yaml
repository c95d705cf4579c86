# A long flight over rough country: 1.27 km along a procedural strip of rolling valleys
# and three ridges across the flight line (terrain.ridges, seeded), rest to rest at ~30 m,
# shaped as the canyon is (planner/README.md, "Plans a pilot would accept").
#
# Why it is here: the flight lasts ~35 s, longer than 16 knots at
# h_max = 0.5 s can. Coarse-to-fine levels that inherited the target's h range failed on
# it (numerical failure, the plan through a ridge); levels that share its duration range
# [N h_min, N h_max] converge. Unbounded, the optimum peaks at 68 m/s, above what the
# daemon accepts as a vehicle state (60 m/s): speed_max keeps it at 45.
#
# Why it needs the global guide: it gives no route, and the straight line runs
# into two ridges; from it (timed 5 s, the default) the cold solve stops at its iteration
# limit and coarse-to-fine ends in numerical failure through a ridge. The guide's route,
# timed rest to rest at 0.7 speed_max (58.8 s), converges over 16, 32, 64, 128 knots
# (tests/test_ridges.cpp).
scenario:
  name: ridges_1km
  vehicle: ../vehicle/helicopter.yaml
  N: 128
  h: [0.05, 0.5]
  weights: {w_u: 1.0, w_alpha: 1.0, w_T: 0.0, w_du: 1.0, w_sideslip: 0.1}
  bounds: {tilt_max: 0.6109, speed_max: 45.0}   # 35 deg; m/s, inside the daemon's 60 m/s envelope
  start:
    p: [10.0, 0.0, 30.0]
    rpy: [0.0, 0.0, 0.0]
  goal:
    p: [1280.0, 0.0, 28.0]
    orientation: yaw
    yaw: 0.0
  ceiling: 42.0                  # 4 m above the highest crest on the line: it must thread
  terrain:
    ridges: {length: 1300.0, width: 200.0, ridges: 3, ridge_height: 20.0, roughness: 1.0, seed: 7}
    resolution: 2.0
    z_range: [-2.0, 80.0]
    field_box: [-5.0, -60.0, -2.0, 1295.0, 60.0, 75.0]
    safety_distance: 0.5
    midpoints: true
