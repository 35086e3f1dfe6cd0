# Pareto front of corner time against frame mass on the reference kart
# (docs/optimisation.md, "Pareto fronts"): the wall of the principal
# structure and the rear axle's diameter and wall, within the regulations;
# the 90 deg, 12 m corner on a 4 ms step.  Run it with
#   kartopt pareto --run objectives/pareto-time-mass.yaml --threads 2
name: pareto-time-mass
frame: reference-kart.yaml
maneuver: maneuvers/corner.yaml
maneuver_settings: {dt_ms: 4, speed_tol_m_per_s: 0.2}
variables:
  - group: main
    t_mm: {lower: 1.5, upper: 2.5, start: 2}
  - group: axle
    od_mm: {lower: 40, upper: 50, start: 45}
    t_mm: {lower: 3.0, upper: 4.0, start: 3.0}
objective: [corner_time, frame_mass]
constraints:
  - {type: no_rollover}
algorithm: {name: LN_COBYLA, maxeval: 20, xtol_rel: 1.0e-3, seed: 1}
