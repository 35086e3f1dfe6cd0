# DOF 7 does not exist
extend: small.yaml
links:
  - {name: extra, independent: rl, dependent: [body], dofs: [1, 7]}
