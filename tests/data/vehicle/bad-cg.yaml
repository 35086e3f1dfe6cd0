extend: kart.yaml
vehicle:
  cg: {x_mm: -625, behind_front_axle_mm: 625}
