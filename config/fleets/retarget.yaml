# Goals changed mid-flight: four vehicles on the 30 m circle of the swap, 5 m up, fly to
# their antipodes; 4 s later, near the centre, every goal moves to the start of the vehicle
# that was on its right, so that each plans anew at full speed among the others' new
# plans. `at` counts from the first goal.
fleet:
  name: retarget
  scenario: ../scenarios/field.yaml
  sim: ../sim/default.yaml
  vehicles:
    - {start: [30.0, 0.0, 5.0], yaw: 3.14159265,
       goals: [{p: [-30.0, 0.0, 5.0], yaw: 3.14159265}, {p: [0.0, 30.0, 5.0], yaw: 1.57079633, at: 4.0}]}
    - {start: [0.0, 30.0, 5.0], yaw: -1.57079633,
       goals: [{p: [0.0, -30.0, 5.0], yaw: -1.57079633}, {p: [-30.0, 0.0, 5.0], yaw: 3.14159265, at: 4.0}]}
    - {start: [-30.0, 0.0, 5.0], yaw: 0.0,
       goals: [{p: [30.0, 0.0, 5.0], yaw: 0.0}, {p: [0.0, -30.0, 5.0], yaw: -1.57079633, at: 4.0}]}
    - {start: [0.0, -30.0, 5.0], yaw: 1.57079633,
       goals: [{p: [0.0, 30.0, 5.0], yaw: 1.57079633}, {p: [30.0, 0.0, 5.0], yaw: 0.0, at: 4.0}]}
  timeout: 60.0
