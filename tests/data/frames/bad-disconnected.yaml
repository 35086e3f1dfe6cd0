# the rear tube touches nothing
groups:
  main: {od_mm: 30, t_mm: 2}
points:
  hub_fl: [0, 400, 0]
  hub_fr: [0, -400, 0]
  hub_rl: [-1000, 400, 0]
  hub_rr: [-1000, -400, 0]
  rl: [-1000, 300, 0]
  rr: [-1000, -300, 0]
tubes:
  - {name: front, group: main, from: hub_fl, to: hub_fr}
  - {name: rear, group: main, from: rl, to: rr}
