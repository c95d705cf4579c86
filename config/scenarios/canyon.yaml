# The canyon flight of section V (Fig. 2 of the paper): a 120 m procedural canyon with two
# bends and rough walls; rest to rest from one end to the other at low altitude, under a
# ceiling below the rim. The paper's cost, minimum effort, with T free (w_T = 0): hover
# thrust costs effort every second, which is what sets T.
#
# N = 64: the flight takes ~9.3 s, so h ~ 0.145 s and knots ~2 m apart at ~14 m/s, well
# under the 14 m floor width and the ~9 m horizontal run of the walls; midpoint clearance
# constraints cover the segments in between.
#
# Shaped for a pilot (planner/README.md, "Plans a pilot would accept"): the paper's cost alone tilts
# to 68 deg, flies sideways at up to 15 m/s and holds u_psi at its bound at 83 % of the
# knots. w_du (control rate), w_sideslip (nose along the path) and tilt_max (35 deg)
# give a plan that tilts to 35 deg, slips at most 0.8 m/s and never zig-zags, for 8 %
# more cost; it is within the defect check (1.7 deg per segment).
scenario:
  name: canyon
  vehicle: ../vehicle/helicopter.yaml
  N: 64
  h: [0.05, 0.5]
  weights: {w_u: 1.0, w_alpha: 1.0, w_T: 0.0, w_du: 1.0, w_sideslip: 0.1}
  bounds: {tilt_max: 0.6109}       # 35 deg
  start:
    p: [0.0, 0.0, 3.0]
    rpy: [0.0, 0.0, 0.0]
  goal:
    p: [120.0, 0.0, 3.0]
    orientation: yaw
    yaw: 0.0
  ceiling: 18.0                  # below the 25 m rim: the flight stays in the canyon
  corridor: {x: [-2.0, 122.0], y: [-20.0, 20.0]}   # optional horizontal box for every knot
  terrain:
    canyon: {length: 120.0, width: 14.0, depth: 25.0, bends: 2, amplitude: 12.0, roughness: 1.0, seed: 3}
    resolution: 0.5
    z_range: [-3.0, 30.0]
    field_box: [-5.0, -25.0, -3.0, 125.0, 25.0, 22.0]
    safety_distance: 0.5         # d_s (m)
    midpoints: true
  initial_guess:                 # a coarse route along the canyon, as a global planner gives
    duration: 20.0
    waypoints: [[10.0, 6.000, 3.0], [20.0, 10.392, 3.0], [30.0, 12.000, 3.0], [40.0, 10.392, 3.0], [50.0, 6.000, 3.0], [60.0, 0.000, 3.0], [70.0, -6.000, 3.0], [80.0, -10.392, 3.0], [90.0, -12.000, 3.0], [100.0, -10.392, 3.0], [110.0, -6.000, 3.0]]
