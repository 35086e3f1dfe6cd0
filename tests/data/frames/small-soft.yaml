# small.yaml with thinner rails, the optional bar switched off, a moved hub
# and a heavier driver: every kind of override.
extend: small.yaml
name: small-soft
overrides:
  groups:
    main: {od_mm: 28, t_mm: 1.5}
    bar: {present: false}
  materials:
    alu: {E_GPa: 72}
  points:
    hub_fl: [0, 420, 50]
  masses:
    driver: {mass_kg: 80}
  mesh: {element_length_mm: 50}
