# Paper configuration 1: the original frame (paper, "Vehicle dynamic
# simulations", Fig. 19-20): frames/paper-kart.yaml as it is.
extend: paper-kart.yaml
name: paper-config1
