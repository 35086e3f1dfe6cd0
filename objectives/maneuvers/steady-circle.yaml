# Steady-state circle (ISO 4138 constant radius): a 15 m radius, the speed
# target rising slowly (0.25 m/s^2) from 4 to 20 m/s, a pure-pursuit driver
# holding the circle.  The understeer gradient is the slope of the mean
# front road-wheel angle against the lateral acceleration between ay_low and
# ay_high; the maximum lateral acceleration is the largest reached while
# the CG stays within max_offset of the circle and the kart does not spin.
name: steady-circle
kind: circle
radius_m: 15
speed:
  start_m_per_s: 4
  end_m_per_s: 20
  ramp_m_per_s2: 0.25
understeer_fit:
  ay_low_g: 0.1
  ay_high_g: 0.4
  from_s: 3       # after the start transient (the kart starts straight, on the tangent)
max_offset_m: 2
max_sideslip_deg: 20    # a larger body slip angle is a spin: the run ends
driver:
  preview_time_s: 0.25
  preview_min_m: 2
  max_steer_deg: 25
solver:
  dt_ms: 1
  loads: iterate
