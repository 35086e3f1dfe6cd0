# Maximum inner-rear lift (DESIGN.md 4; the paper's section on the lifting
# of the rear internal tire): the time the inner rear wheel is off the
# ground during the cornering phase of the paper's three-phase corner
# (objectives/maneuvers/paper-corner.yaml, Fig. 18), with all four wheels
# down while braking and accelerating (the paper's phases 1 and 3) and no
# rollover.  Variables: the principal structure's wall and the rear axle,
# the rear bar enumerated.
name: lift
frame: reference-kart.yaml
maneuver: maneuvers/paper-corner.yaml
variables:
  - group: main
    od_mm: {lower: 28, upper: 32, start: 32}
    t_mm: {lower: 1.5, upper: 2.5, start: 2}
  - group: axle
    od_mm: {lower: 40, upper: 50, start: 45}
    t_mm: {lower: 2.9, upper: 4.0, start: 3}
switches:
  - group: rear_bar
objective: inner_rear_lift
constraints:
  - {type: frame_mass, max_kg: 16.5}
  - {type: wheels_down, phases: [braking, acceleration], allow_s: 0.05}
  - {type: no_rollover}
algorithm: {name: LN_COBYLA, maxeval: 40, xtol_rel: 1.0e-3, seed: 1}
