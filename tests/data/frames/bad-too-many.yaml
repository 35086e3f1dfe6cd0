# the small frame and one rail 120 m long: at 0.1 mm, 1.2e6 elements
extend: small.yaml
mesh: {element_length_mm: 0.1}
points:
  far_a: [-60000, 0, 0]
  far_b: [60000, 0, 0]
tubes:
  - {name: rail, group: main, from: far_a, to: far_b}
