# Paper configuration 2: the original without the rear stiffening bar (a
# set-up part; the member stays in the topology with no stiffness or mass).
extend: paper-kart.yaml
name: paper-config2
overrides:
  groups:
    rear_bar: {present: false}
