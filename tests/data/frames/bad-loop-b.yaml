# extends bad-loop-a.yaml, which extends this file
extend: bad-loop-a.yaml
overrides:
  groups: {main: {od_mm: 28}}
