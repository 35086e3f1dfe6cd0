# the base has no group 'rear_bar2'
extend: small.yaml
overrides:
  groups:
    rear_bar2: {present: false}
