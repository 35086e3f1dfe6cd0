extend: kart.yaml
vehicle:
  steering: {outer_left: [-20, 300], max_steering_wheel_deg: 40}
