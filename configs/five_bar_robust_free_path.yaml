# The best motion from the paper's C0 to Cf (configs/five_bar_free_path.yaml) for an unknown
# payload of 0 to 0.5 kg at C. The planner's model carries the centre (0.25 kg). The
# optimiser chooses the crossing so that the condition's sensitivity to the payload vanishes
# there (ocp.robust.insensitive), and the torques stay within the limit at both ends of the
# box (vertex_torques). result.json's "robustness" certifies it. The plan keeps 10 % of the
# drives' 0.3435 N·m for the feedback that tracks it (0.31 N·m planned):
# configs/study_five_bar_robust_monte_carlo.yaml runs it on sampled payloads.
schema_version: 1
mechanism:
  name: five_bar
  options: {model: rigid_bodies}
path:                       # its ends are the poses to join; the line is the first guess
  kind: line
  start: [0.1, 0.345]
  goal: [-0.1, 0.145]
free_path:
  crossings: null
  bows: [0.25, -0.25]       # from the straight line IPOPT finds no insensitive crossing
initial_guess:
  name: quintic
  kind: quintic
  duration: 2.0
ocp:
  torque_limit: 0.31        # N·m: the drives' 0.3435 less a 10 % reserve for feedback
  objective: {time: 1.0}
  nodes: 100
  robust: {insensitive: true, vertex_torques: true}
  ipopt: {max_iter: 500}
uncertainty:
  payload: {mass: [0.0, 0.5]}   # kg, a point mass at C
  controller_period: 0.001
