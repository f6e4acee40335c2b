# The paper's 5R from C0 to Cf with joint ranges: the actuated joints within [min, max]
# (rad) and the elbow at D (the passive joint between links 3 and 4, declared by the 5R)
# below 1.75 rad. The straight line bends that elbow to 1.78 rad, so along the line
# `solve` refuses the problem (remove the free_path section to see it: the joint and
# the pose are named). With the path left to the optimiser the ranges are constraints:
# the plan keeps inside them, is certified, and result.json reports each margin.
schema_version: 1
mechanism:
  name: five_bar
  options: {model: rigid_bodies}
path:                       # its ends are the poses to join; the line is the first guess
  kind: line
  start: [0.1, 0.345]
  goal: [-0.1, 0.145]
free_path:
  bows: [0.0, 0.25, -0.25]
initial_guess:
  name: quintic
  kind: quintic
  duration: 2.0
ocp:
  torque_limit: 0.3435
  joint_range: [[1.0, 2.5], [1.05, 2.0]]      # q1, q2
  passive_joint_range: {elbow_D: [1.4, 1.75]}
  objective: {time: 1.0}
  nodes: 100
certification:
  samples: 4001
workspace:
  bounds: [[-0.5, 0.5], [-0.3, 0.55]]
  resolution: 250
