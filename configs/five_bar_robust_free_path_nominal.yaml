# The nominal plan beside configs/five_bar_robust_free_path.yaml: the same minimum-time free
# path for the box centre (a 0.25 kg payload at C), from the same initial paths, without
# ocp.robust. result.json's "robustness" gives its sensitivity to the payload and its margin.
schema_version: 1
mechanism:
  name: five_bar
  options: {model: rigid_bodies}
path:                       # its ends are the poses to join; the line is the first guess
  kind: line
  start: [0.1, 0.345]
  goal: [-0.1, 0.145]
free_path:
  crossings: null
  bows: [0.25, -0.25]       # from the straight line IPOPT finds no insensitive crossing
initial_guess:
  name: quintic
  kind: quintic
  duration: 2.0
ocp:
  torque_limit: 0.31        # N·m: the drives' 0.3435 less a 10 % reserve for feedback
  objective: {time: 1.0}
  nodes: 100
  ipopt: {max_iter: 500}
uncertainty:
  payload: {mass: [0.0, 0.5]}   # kg, a point mass at C
  controller_period: 0.001
