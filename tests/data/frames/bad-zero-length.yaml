# two points at the same place make a zero-length tube
groups:
  main: {od_mm: 30, t_mm: 2}
points:
  hub_fl: [0, 400, 0]
  hub_fr: [0, -400, 0]
  hub_rl: [-1000, 400, 0]
  hub_rr: [-1000, -400, 0]
  also_fl: [0, 400, 0]
tubes:
  - {group: main, from: hub_fl, to: also_fl}
