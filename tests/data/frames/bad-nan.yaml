# a coordinate that is not a number
groups:
  main: {od_mm: 30, t_mm: 2}
points:
  hub_fl: [0, 400, 0]
  hub_fr: [0, -400, 0]
  hub_rl: [-1000, 400, 0]
  hub_rr: [-1000, -400, 0]
  seat: [-500, nan, 0]
