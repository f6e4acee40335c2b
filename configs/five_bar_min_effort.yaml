# Minimum effort (the integral of tau^T tau) along the paper's line in the paper's 2 s,
# rest to rest, under the torque limit of five_bar_min_time.yaml.
schema_version: 1
mechanism:
  name: five_bar
  options: {model: rigid_bodies}
path:
  kind: line
  start: [0.1, 0.345]
  goal: [-0.1, 0.145]
initial_guess:
  name: paper_method
  kind: paper_method
  duration: 2.0
  crossing_time: 1.0
  crossing_rate: 1.0
ocp:
  torque_limit: 0.3435
  objective: {effort: 1.0}
  final_time: 2.0
  nodes: 100
certification:
  samples: 4001
workspace:
  bounds: [[-0.5, 0.5], [-0.3, 0.55]]
  resolution: 250
