# Scenario A: rest at the origin to rest at (10, 5, 2), R = I at both ends.
scenario:
  name: a_reach
  vehicle: ../vehicle/helicopter_paper.yaml   # relative to this file
  N: 16
  h: [0.02, 0.5]
  weights: {w_u: 1.0, w_alpha: 1.0, w_T: 0.0}
  start:
    p: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]          # roll, pitch, yaw (rad): R = Rz(yaw) Ry(pitch) Rx(roll)
    Omega: [0.0, 0.0, 0.0]        # body rate at t_0 (end_conditions: average: Omega_0)
    velocity: [0.0, 0.0, 0.0]     # velocity at t_0 (end_conditions: average: (p_1 - p_0)/h)
  goal:
    p: [10.0, 5.0, 2.0]
    orientation: full             # full | yaw | free
    rpy: [0.0, 0.0, 0.0]
    Omega: [0.0, 0.0, 0.0]        # at t_N (end_conditions: average: Omega_{N-1})
    velocity: [0.0, 0.0, 0.0]     # at t_N (end_conditions: average: (p_N - p_{N-1})/h)
