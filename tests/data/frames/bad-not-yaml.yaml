groups: {main: [od_mm: 30, t_mm: 2
points: ]]
