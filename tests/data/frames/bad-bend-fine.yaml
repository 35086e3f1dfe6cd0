# a bend angle per element that would divide a 100 mm bend into elements of 0.18 um
extend: small.yaml
mesh: {max_bend_angle_deg: 0.0001}
