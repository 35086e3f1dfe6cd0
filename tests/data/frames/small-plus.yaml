# small.yaml plus definitions: a new point and tube (appended), a group
# redefined as a whole (replaced), a new case and a redefined case, a new
# mass; the base's own keys are kept.
extend: small.yaml
mesh: {element_length_mm: 100}
points:
  nose: [300, 0, 0]
groups:
  plate: {b_mm: 50, h_mm: 6}      # replaces the base's 40 x 5 plate
tubes:
  - {name: nose_l, group: main, from: fl, to: nose}
  - {name: nose_r, group: main, from: nose, to: fr}
masses:
  - {name: ballast, at: nose, mass_kg: 5, bare: true}
cases:
  twist:                           # replaces the base's case
    supports:
      - {at: rl, dofs: all}
    loads:
      - {at: fr, force_N: [0, 0, -50]}
  push:
    supports:
      - {at: rr, dofs: 123456}
    loads:
      - {at: nose, force_N: [-10, 0, 0]}
