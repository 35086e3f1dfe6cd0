extend: kart.yaml
vehicle:
  steering: {castor_deg: 14}
