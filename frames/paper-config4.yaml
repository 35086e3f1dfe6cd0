# Paper configuration 4: the principal structure (loop and cross tubes) in
# 28x2 mm tube instead of 32x2 mm.
extend: paper-kart.yaml
name: paper-config4
overrides:
  groups:
    main: {od_mm: 28, t_mm: 2}
