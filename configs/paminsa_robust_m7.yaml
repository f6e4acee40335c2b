# PAMINSA's minimum-time line robust over its counterweights m7 alone (+-3 %): the plan of
# the Monte Carlo (study_paminsa_robust_monte_carlo.yaml). The rotary drives plan at 27 of their
# 30 N·m, leaving the rest to the joint PD that tracks the plan. Margin 0.2 is about the most
# this line allows at a 1 ms controller period under 27 N·m (0.25 is infeasible;
# docs/robustness.md says why).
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
  robust: {margin: 0.2, vertex_torques: false}
uncertainty:
  parameters:
    - {name: m7, select: "m7_*.mass", relative: 0.03}
  controller_period: 0.001
