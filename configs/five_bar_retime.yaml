# Re-time the paper's line C0 -> Cf with toppra under the torque limit of
# five_bar_min_time.yaml (0.3435 N·m, both drives), through the Type-2 crossing.
# Add velocity/acceleration/deceleration limits (rad/s, rad/s²) as the drives need.
schema_version: 1
mechanism:
  name: five_bar
  options: {model: rigid_bodies}
path:
  kind: line
  start: [0.1, 0.345]
  goal: [-0.1, 0.145]
retime:
  torque_limit: 0.3435
  grid: 400
certification:
  samples: 4001
workspace:
  bounds: [[-0.5, 0.5], [-0.3, 0.55]]
  resolution: 250
