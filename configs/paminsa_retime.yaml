# Re-time PAMINSA's line P0 -> Pf with toppra under the drive limits of
# paminsa_min_time.yaml (30 N·m rotary, 320 N vertical), through the Type-2 crossing.
schema_version: 1
mechanism:
  name: paminsa
path:
  kind: line
  start: [0.0, 0.0, -0.45, 0.0]
  goal: [0.3, 0.0, -0.45, 0.0]
retime:
  torque_limit: [30.0, 30.0, 30.0, 320.0]
  grid: 400
workspace:              # the (x, y) plane at z = -0.45 m, phi = 0
  bounds: [[-0.4, 0.4], [-0.4, 0.4]]
  axes: [0, 1]
  fixed: [0.0, 0.0, -0.45, 0.0]
  resolution: 150
