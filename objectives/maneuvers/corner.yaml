# Closed-loop corner for the corner time (DESIGN.md 3.9): a 90 deg left-hand
# corner of 12 m radius between a 60 m entry straight and a 40 m exit
# straight, 7 m wide.  A pure-pursuit driver follows the centre line; the
# speed strategy brakes at brake_decel (3.5 m/s^2: the rear brake alone,
# at the tires' 0.9 longitudinal friction, manages about 4) to the corner speed, holds it on the
# arc and accelerates (drive-limited) on the exit.  The corner speed is the
# fastest one, found by bisection in [low, high] to tol, at which the CG
# stays at least edge_margin (auto: half the widest track) inside the track
# edges from the entry gate to the exit gate; the corner time is the time
# between the gates (stations along the centre line) at that speed.
name: corner
kind: corner
path:
  entry_m: 60
  radius_m: 12
  angle_deg: 90
  exit_m: 40
  track_width_m: 7
driver:
  preview_time_s: 0.25
  preview_min_m: 2
  max_steer_deg: 25
speed:
  entry_m_per_s: 18
  brake_decel_m_per_s2: 3.5
  exit_m_per_s: 30
search:
  low_m_per_s: 5
  high_m_per_s: 16
  tol_m_per_s: 0.05
gates:
  in_m: 10
  out_m: 90
edge_margin_m: auto
max_sideslip_deg: 20    # a larger body slip angle counts as a spin (control lost)
time_limit_s: 30
solver:
  dt_ms: 1
  loads: iterate
