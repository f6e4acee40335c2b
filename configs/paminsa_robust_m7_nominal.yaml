# The nominal plan beside configs/paminsa_robust_m7.yaml: the same minimum-time problem without
# ocp.robust (its robustness section: margin over m7 +-3 %).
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
  torque_limit: [27.0, 27.0, 27.0, 320.0]   # N·m: 10 % of the rotary drives' 30 left to feedback
  objective: {time: 1.0}
  nodes: 100
  compile: true
uncertainty:
  parameters:
    - {name: m7, select: "m7_*.mass", relative: 0.03}
  controller_period: 0.001
