# A small valid frame for the reader tests: a 1000 x 600 mm rectangle of
# 30x2 tube with one bent corner, a cross tube ending on the side rails, an
# arc, an optional bar and a rear axle in two bearings.
name: small
mesh: {element_length_mm: 100}
materials:
  alu: {E_GPa: 70, nu: 0.33, density_kg_m3: 2700, yield_MPa: 250}
groups:
  main: {od_mm: 30, t_mm: 2}
  axle: {od_mm: 40, t_mm: 3}
  bar: {od_mm: 20, material: alu, optional: true}
  plate: {b_mm: 40, h_mm: 5}
points:
  fl: [0, 300, 0]
  fr: [0, -300, 0]
  rl: [-1000, 300, 0]
  rr: [-1000, -300, 0]
  corner: [200, 0, 0]      # a bend corner, not on the tube
  ml: [-500, 300, 0]       # on the left rail: splits it
  mr: [-500, -300, 0]
  a0: [-200, 300, 0]
  a1: [-300, 200, 0]
  a2: [-200, 100, 0]       # arc a0 -> a1 -> a2: radius 100 mm, half a circle
  bl: [-1000, 300, 50]
  br: [-1000, -300, 50]
  hub_fl: [0, 400, 50]
  hub_fr: [0, -400, 50]
  hub_rl: [-1000, 400, 50]
  hub_rr: [-1000, -400, 50]
  body: [-500, 0, 200]
tubes:
  - {name: front, group: main, path: [fl, corner, fr], bend_radius_mm: 100}
  - {name: left, group: main, from: fl, to: rl}
  - {name: right, group: main, from: fr, to: rr}
  - {name: rear, group: main, from: rl, to: rr}
  - {name: cross, group: bar, from: ml, to: mr}
  - {name: loop, group: main, arc: {from: a0, through: a1, to: a2}}
  - {name: axle, group: axle, from: hub_rl, to: hub_rr}
  - {name: post_l, group: plate, from: rl, to: bl}
  - {name: post_r, group: plate, from: rr, to: br}
links:
  - {name: spindle_fl, independent: fl, dependent: [hub_fl]}
  - {name: spindle_fr, independent: fr, dependent: hub_fr}
body: {point: body, attach: [ml, mr], dofs: 123}
masses:
  - {name: driver, at: body, mass_kg: 75, inertia_kg_m2: [5, 6, 7]}
  - {name: plate, at: ml, mass_kg: 1.5, bare: true}
cases:
  twist:
    bare: true
    supports:
      - {at: rl, dofs: all}
      - {at: rr, dofs: 123456}
    loads:
      - {at: fl, force_N: [0, 0, -100]}
    measure: {left: fl, right: fr}
    torsion: {at: fl, lever_arm_mm: 300}
vehicle: {anything: [1, 2, 3]}
