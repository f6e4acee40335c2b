# The nominal plan beside configs/five_bar_robust.yaml: the same minimum-time problem for the
# box centre (a 0.25 kg payload at C), without ocp.robust. Its robustness section shows how
# little of the 0-0.5 kg box it survives (margin 0.016 at a 1 ms controller period).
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
  torque_limit: 0.3435      # N·m, both drives
  objective: {time: 1.0}
  nodes: 100
  start: {sd: 0.0, sdd: 0.0}
  end: {sd: 0.0, sdd: 0.0}
uncertainty:
  payload: {mass: [0.0, 0.5]}   # kg, a point mass at C
  controller_period: 0.001      # s
