# Vehicle data of the reference kart for the problem files in objectives/
# (read through their `vehicle:` key; the hub positions come from the
# frame).  The paper's Table 1 (mass 135 kg, yaw inertia 11 kg m^2, CG 625 mm
# behind the front axle and 246 mm high) with the Lot & Dal Bianco (2016)
# set-up of DESIGN.md section 5: Magic Formula tires of 139 mm radius, radial
# stiffness 64.5 N/mm front and 61.3 N/mm rear at 0.8 bar, rear axle 0.2 kg
# m^2, brake 200 N m, engine 20.1 kW; the reference steering linkage
# (docs/vehicle.md) with 20 deg caster and 12 deg kingpin inclination.
# It extends the paper's frame, so it is also a complete frame file (see
# reference-kart.yaml, the name the problem files use as their frame).
extend: ../frames/paper-kart.yaml
name: reference-vehicle
vehicle:
  mass_kg: 135
  yaw_inertia_kg_m2: 11.0
  cg: {behind_front_axle_mm: 625, y_mm: 0, height_mm: 246}
  tires:
    front:
      model: magic
      radius_mm: 139
      pressure_bar: 0.8
      stiffness_table: {pressure_bar: [0.4, 0.6, 0.8, 1.0], k_N_per_mm: [50.0, 57.0, 64.5, 71.0]}
    rear:
      model: magic
      radius_mm: 139
      pressure_bar: 0.8
      stiffness_table: {pressure_bar: [0.4, 0.6, 0.8, 1.0], k_N_per_mm: [47.5, 54.5, 61.3, 68.0]}
  steering:
    caster_deg: 20
    kingpin_inclination_deg: 12
    spindle_mm: 170
    max_steering_wheel_deg: 40
  rear_axle_inertia_kg_m2: 0.2
  drive_torque_max_N_m: 250
  brake_torque_max_N_m: 200
  engine_power_kW: 20.1
  paper_mode: false
