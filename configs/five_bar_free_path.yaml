# The best motion from the paper's C0 to Cf, the path chosen by the optimiser: rest to
# rest, minimum time, tau_max as in five_bar_min_time.yaml. Start and goal lie on both
# sides of the Type-2 locus, so the plan crosses it once, where the optimiser decides.
schema_version: 1
mechanism:
  name: five_bar
  options: {model: rigid_bodies}
path:                       # its ends are the poses to join; the line is the first guess
  kind: line
  start: [0.1, 0.345]
  goal: [-0.1, 0.145]
free_path:
  crossings: null           # the fewest the signs of det A allow (here 1)
  bows: [0.0, 0.25, -0.25]  # initial paths: the line, and bowed by ±25 % of its length
initial_guess:              # the time law of the initial paths
  name: quintic
  kind: quintic
  duration: 2.0
ocp:
  torque_limit: 0.3435
  objective: {time: 1.0}
  nodes: 100
  refinement:               # where the certificate finds tau_max exceeded between nodes:
    mode: interior          # bound those intervals inside (the 100 nodes stay); `nodes`
    max_rounds: 4           # halves them instead (configs/five_bar_free_path_refined.yaml)
certification:
  samples: 4001
workspace:
  bounds: [[-0.5, 0.5], [-0.3, 0.55]]
  resolution: 250
