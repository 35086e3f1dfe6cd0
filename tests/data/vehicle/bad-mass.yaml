extend: kart.yaml
vehicle:
  mass_kg: -135
