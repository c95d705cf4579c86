# dmoc-sim: the simulated vehicle.
simulator:
  vehicle: ../vehicle/helicopter.yaml   # relative to this file
  dt: 0.001                             # RK4 step (s): 1 kHz
  publish_hz: 100                       # state messages per second
  control: tracking                     # onboard tracking controller; open_loop: plan controls as they are
  hold_after: 0.2                       # s past the plan's end (or no plan): hold position and heading
  plan_timeout: 0.5                     # s without a new plan: stop along the plan flown, then hold (0: fly it out)
  braking: 3.0                          # m/s^2 of that stop
  max_plan_lead: 2.0                    # s: a plan may start this far ahead (flown from then on); later ones are refused
  gains: {position: 1.5, velocity: 6.0, position_integral: 1.0, attitude: 100.0, rate: 20.0}
  initial: {p: [0.0, 0.0, 3.0], rpy: [0.0, 0.0, 0.0]}
  wind: {steady: [0.5, 0.0, 0.0], gust_amplitude: 0.3, gust_period: 4.0, drag: 0.2, seed: 1}
  mismatch: {mass_scale: 1.03, inertia_scale: 1.05}
