# only optional groups can be switched off
extend: small.yaml
overrides:
  groups:
    main: {present: false}
