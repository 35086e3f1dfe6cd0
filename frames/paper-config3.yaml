# Paper configuration 3: the rear axle 45x3 mm replaced by a softer 35x2 mm one.
extend: paper-kart.yaml
name: paper-config3
overrides:
  groups:
    axle: {od_mm: 35, t_mm: 2}
