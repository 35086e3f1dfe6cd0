# The paper's handling-model validation (Fig. 17): a sinusoidal steer input,
# period 1 s, amplitude 5 deg, at a constant longitudinal speed of 15 m/s
# held by the proportional speed control law.  The 5 deg are taken as the
# steering-wheel angle (the paper does not say; at the road wheels 5 deg at
# 15 m/s would ask for about 1.8 g, past the tires' limit, while the paper's
# validation run is a linear-range comparison).  The reference linkage
# (about 1:1.2) turns that into about 4 deg at the wheels.
name: paper-sine
kind: sine
steer_input: steering_wheel
speed_m_per_s: 15
duration_s: 5
sine:
  amplitude_deg: 5
  period_s: 1
  start_s: 0.5
solver:
  dt_ms: 1
  integrator: rk4
  loads: iterate
