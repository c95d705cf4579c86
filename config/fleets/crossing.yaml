# A four-way crossing over the ridges (config/scenarios/crossing.yaml): from the middle of
# each side of a 100 m square, 9 m up, to the opposite side; all four meet over the
# centre; the two from west and east climb over the ridges (the western crest is higher
# than their start). Take 2 (west and east, head on) or 4.
fleet:
  name: crossing
  scenario: ../scenarios/crossing.yaml
  sim: ../sim/default.yaml
  vehicles:
    - {start: [5.0, 0.0, 9.0], yaw: 0.0, goals: [{p: [95.0, 0.0, 9.0], yaw: 0.0}]}
    - {start: [95.0, 0.0, 9.0], yaw: 3.14159265, goals: [{p: [5.0, 0.0, 9.0], yaw: 3.14159265}]}
    - {start: [50.0, -45.0, 9.0], yaw: 1.57079633, goals: [{p: [50.0, 45.0, 9.0], yaw: 1.57079633}]}
    - {start: [50.0, 45.0, 9.0], yaw: -1.57079633, goals: [{p: [50.0, -45.0, 9.0], yaw: -1.57079633}]}
  timeout: 60.0
