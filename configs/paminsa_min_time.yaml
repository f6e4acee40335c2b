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
  ipopt: {hessian_approximation: limited-memory}   # 2.5x faster here, same optimum (benchmarks/README.md)
  # compile: true   # the node torque in C: IPOPT 17 s -> 2.5 s once compiled, but the first
  #                 # compile takes about 2 minutes (then kept in the cache folder)
workspace:              # the (x, y) plane at z = -0.45 m, phi = 0
  bounds: [[-0.4, 0.4], [-0.4, 0.4]]
  axes: [0, 1]
  fixed: [0.0, 0.0, -0.45, 0.0]
  resolution: 150
