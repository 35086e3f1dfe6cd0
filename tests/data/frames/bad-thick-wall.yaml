# a wall of half the outer diameter is a solid bar
groups:
  main: {od_mm: 30, t_mm: 2}
  axle: {od_mm: 40, t_mm: 20}
points:
  hub_fl: [0, 400, 0]
  hub_fr: [0, -400, 0]
  hub_rl: [-1000, 400, 0]
  hub_rr: [-1000, -400, 0]
tubes:
  - {group: main, from: hub_fl, to: hub_fr}
