# An open field: flat ground at z = 0 and nothing else, for fleets that must keep away
# from each other only (config/fleets/circle.yaml). Shaped as the canyon is (planner/README.md,
# "Plans a pilot would accept"). The start and goal are one circle flight's; fleets replace
# them per vehicle.
scenario:
  name: field
  vehicle: ../vehicle/helicopter.yaml
  N: 32
  h: [0.05, 0.5]
  weights: {w_u: 1.0, w_alpha: 1.0, w_T: 0.0, w_du: 1.0, w_sideslip: 0.1}
  bounds: {tilt_max: 0.6109}       # 35 deg
  start:
    p: [30.0, 0.0, 5.0]
    rpy: [0.0, 0.0, 3.14159265358979]
  goal:
    p: [-30.0, 0.0, 5.0]
    orientation: yaw
    yaw: 3.14159265358979
  ceiling: 20.0
  obstacles:
    floor: {offset: 1.0}           # every knot 1 m or more above the ground
