# PAMINSA's line P0 -> Pf through the Type-2 circle at Ps = (0.25, 0), rest to rest in
# minimum time. The rotary drives are limited to 30 N·m (about the peak of the paper's
# two-piece law rebuilt by `optsing analyze configs/paminsa_paper.yaml`, 29.2 N·m), the
# vertical drive to 320 N (it holds the robot's weight, ~309 N, throughout).
schema_version: 1
mechanism:
  name: paminsa
path:
  kind: line
  start: [0.0, 0.0, -0.45, 0.0]   # P0: x, y, z (m), phi (rad)
  goal: [0.3, 0.0, -0.45, 0.0]    # Pf
initial_guess:
  name: paper_method
  kind: paper_method
  variable: x
  duration: 2.4
  crossing_time: 1.2
  crossing_rate: 0.2     # m/s
ocp:
  torque_limit: [30.0, 30.0, 30.0, 320.0]   # N·m (q1..q3), N (qv)
  objective: {time: 1.0}
  nodes: 100
  # The node torque in C (and its derivatives): IPOPT 13 s -> 1.0 s (26 iterations, the
  # exact Hessian). The first run compiles it, about 45 s, into the cache folder;
  # later runs, other limits and other masses load it (benchmarks/README.md).
  compile: true
workspace:              # the (x, y) plane at z = -0.45 m, phi = 0
  bounds: [[-0.4, 0.4], [-0.4, 0.4]]
  axes: [0, 1]
  fixed: [0.0, 0.0, -0.45, 0.0]
  resolution: 150
