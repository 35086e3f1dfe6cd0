extend: kart.yaml
vehicle:
  tires:
    rear: {model: radial}
