# The 5R's minimum-time crossing of the paper's line (configs/five_bar_min_time.yaml) for an
# unknown payload of 0 to 0.5 kg at the tool point C, robust over the whole box. The plan is
# made for the box centre (0.25 kg). ocp.robust asks that at the crossing the worst case over
# margin x box of the singular coefficient k (|tau| ~ k/|t - t_c| once the condition fails)
# leaves the torque over its limit only within one 1 ms controller period of the crossing,
# and bounds the nodes' torques at the box's vertices. result.json's "robustness" certifies it: the residual's
# sensitivity to the payload, the worst-case k, the margin reached, the worst-case torques.
# Without ocp.robust the same plan has margin 0.016 (docs/robustness.md).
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
  robust: {margin: 1.0, vertex_torques: true}
uncertainty:
  payload: {mass: [0.0, 0.5]}   # kg, a point mass at C
  controller_period: 0.001      # s
