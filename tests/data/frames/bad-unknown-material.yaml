# a group names a material that is not defined
extend: small.yaml
groups:
  main: {od_mm: 30, t_mm: 2, material: titanium}
