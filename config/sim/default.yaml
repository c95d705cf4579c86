# dmoc-sim: the simulated vehicle.
simulator:
  vehicle: ../vehicle/helicopter.yaml   # relative to this file
  dt: 0.001                             # RK4 step (s): 1 kHz
  publish_hz: 100                       # state messages per second
  stale_after: 1.0                      # s past the plan's end (or no plan): hover thrust
  initial: {p: [0.0, 0.0, 3.0], rpy: [0.0, 0.0, 0.0]}
  wind: {steady: [0.5, 0.0, 0.0], gust_amplitude: 0.3, gust_period: 4.0, drag: 0.2, seed: 1}
  mismatch: {mass_scale: 1.03, inertia_scale: 1.05}
