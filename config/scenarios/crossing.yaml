# A four-way crossing over rough country: 100 m square of rolling ground with two ridges
# across x (terrain.ridges, seeded), for fleets that must keep away from the terrain and
# from each other at once (config/fleets/crossing.yaml). Shaped as the canyon is
# (planner/README.md, "Plans a pilot would accept"). The start and goal are the west to
# east flight's; fleets replace them per vehicle.
scenario:
  name: crossing
  vehicle: ../vehicle/helicopter.yaml
  N: 48
  h: [0.05, 0.5]
  weights: {w_u: 1.0, w_alpha: 1.0, w_T: 0.0, w_du: 1.0, w_sideslip: 0.1}
  bounds: {tilt_max: 0.6109}       # 35 deg
  start:
    p: [5.0, 0.0, 9.0]
    rpy: [0.0, 0.0, 0.0]
  goal:
    p: [95.0, 0.0, 9.0]
    orientation: yaw
    yaw: 0.0
  ceiling: 20.0
  terrain:
    ridges: {length: 100.0, width: 100.0, ridges: 2, ridge_height: 7.0, ridge_width: 8.0, valley_amplitude: 2.0, wavelength: 80.0, roughness: 0.3, seed: 11}
    resolution: 0.5
    z_range: [-2.0, 30.0]
    field_box: [-5.0, -55.0, -2.0, 105.0, 55.0, 28.0]
    safety_distance: 0.5
    midpoints: true
