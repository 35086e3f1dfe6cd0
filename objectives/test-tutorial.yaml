# The NLopt tutorial problem through the optimisation driver (tests, and a
# check of the driver without the kart model): min sqrt(x2) subject to
# x2 >= (2 x1)^3 and x2 >= (1 - x1)^3; optimum 0.5443311 at (1/3, 8/27).
name: test-tutorial
model: analytic
function: nlopt_tutorial
variables:
  - {name: x1, lower: -10, upper: 10, start: 1.234}
  - {name: x2, lower: 0, upper: 10, start: 5.678}
algorithm:
  name: LN_COBYLA
  maxeval: 200
  xtol_rel: 1.0e-6
  seed: 1
