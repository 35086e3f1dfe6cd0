extend: kart.yaml
vehicle:
  tires:
    front:
      stiffness_table: {pressure_bar: [0.4, 0.8, 0.6], k_N_per_mm: [50, 60, 70]}
