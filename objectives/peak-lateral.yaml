# Maximum peak lateral acceleration through the paper's three-phase corner
# (objectives/maneuvers/paper-corner.yaml): the paper found the stiffer
# configurations reach the higher lateral acceleration and the softest
# axle (configuration 3) the lowest.  Variables: the principal structure
# and the rear axle; frame-mass cap, no rollover.
name: peak-lateral
frame: reference-kart.yaml
maneuver: maneuvers/paper-corner.yaml
variables:
  - group: main
    od_mm: {lower: 28, upper: 32, start: 32}
    t_mm: {lower: 1.5, upper: 2.5, start: 2}
  - group: axle
    od_mm: {lower: 40, upper: 50, start: 45}
    t_mm: {lower: 2.9, upper: 4.0, start: 3}
objective: peak_lateral_accel
constraints:
  - {type: frame_mass, max_kg: 16.5}
  - {type: no_rollover}
algorithm: {name: LN_COBYLA, maxeval: 40, xtol_rel: 1.0e-3, seed: 1}
