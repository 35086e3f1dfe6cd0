# the bends need more than the segment between them
groups:
  main: {od_mm: 30, t_mm: 2}
points:
  hub_fl: [0, 400, 0]
  hub_fr: [0, -400, 0]
  hub_rl: [-1000, 400, 0]
  hub_rr: [-1000, -400, 0]
  c: [-500, 0, 0]
tubes:
  - {group: main, path: [hub_fl, c, hub_fr], bend_radius_mm: 10000}
