# The canyon both ways: vehicles enter from both ends and swap; take 2 (one from each end,
# 3 m up) or 4 (two from each end, 3 and 10 m up: stacked 7 m apart, 3.5 m in the downwash
# metric, clear of the 3 m full plans keep; 5 m would put each goal inside the other's).
fleet:
  name: canyon
  scenario: ../scenarios/canyon.yaml
  sim: ../sim/default.yaml
  vehicles:
    - {start: [0.0, 0.0, 3.0], yaw: 0.0, goals: [{p: [120.0, 0.0, 3.0], yaw: 0.0}]}
    - {start: [120.0, 0.0, 3.0], yaw: 3.14159265, goals: [{p: [0.0, 0.0, 3.0], yaw: 3.14159265}]}
    - {start: [0.0, 0.0, 10.0], yaw: 0.0, goals: [{p: [120.0, 0.0, 10.0], yaw: 0.0}]}
    - {start: [120.0, 0.0, 10.0], yaw: 3.14159265, goals: [{p: [0.0, 0.0, 10.0], yaw: 3.14159265}]}
  timeout: 60.0
