# The circle swap (MADER, RMADER and EGO-Swarm's standard test): K vehicles on a 30 m
# circle, 5 m up, facing its centre, each flying to its antipode; all meet in the middle.
# A seed moves each start and goal by up to `jitter` metres.
fleet:
  name: circle
  scenario: ../scenarios/field.yaml
  sim: ../sim/default.yaml
  circle: {radius: 30.0, altitude: 5.0, vehicles: 4, jitter: 0.5}
  timeout: 60.0
