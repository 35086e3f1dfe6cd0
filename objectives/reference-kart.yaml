# The reference kart as the problem files in objectives/ use it: the
# paper's frame (frames/paper-kart.yaml, configuration 1) with the vehicle
# block that file carries (the paper's Table 1 and the Lot & Dal Bianco
# 2016 set-up, DESIGN.md section 5).  A frame file: the best.yaml of a run
# extends it, so every command (check, condense, simulate, compare) reads
# the optimised design together with its set-up.
extend: ../frames/paper-kart.yaml
name: reference-kart
