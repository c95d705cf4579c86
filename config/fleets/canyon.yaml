# The canyon both ways: vehicles enter from both ends 3 m up, two abreast at most (the
# floor is 14 m wide), and swap. Take 2 (one from each end) or 4.
fleet:
  name: canyon
  scenario: ../scenarios/canyon.yaml
  sim: ../sim/default.yaml
  vehicles:
    - {start: [0.0, 0.0, 3.0], yaw: 0.0, goals: [{p: [120.0, 0.0, 3.0], yaw: 0.0}]}
    - {start: [120.0, 0.0, 3.0], yaw: 3.14159265, goals: [{p: [0.0, 0.0, 3.0], yaw: 3.14159265}]}
    - {start: [0.0, 0.0, 8.0], yaw: 0.0, goals: [{p: [120.0, 0.0, 8.0], yaw: 0.0}]}
    - {start: [120.0, 0.0, 8.0], yaw: 3.14159265, goals: [{p: [0.0, 0.0, 8.0], yaw: 3.14159265}]}
  timeout: 60.0
