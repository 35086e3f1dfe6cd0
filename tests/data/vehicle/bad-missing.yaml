# a vehicle block without the mass
extend: kart-frame.yaml
vehicle:
  yaw_inertia_kg_m2: 11
  cg: {behind_front_axle_mm: 625, height_mm: 246}
