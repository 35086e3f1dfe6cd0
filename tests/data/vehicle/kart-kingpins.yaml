# kart.yaml with the kingpins given as coordinates 80 mm inboard of the hubs:
# the reference arms, column and tie rods follow the kingpins.
extend: kart.yaml
vehicle:
  steering: {kingpin_left: [0, 400], kingpin_right: [0, -400], spindle_mm: 80}
