# The 5R from its MJCF file, planned as configs/five_bar_min_time.yaml plans the declared
# robot: minimum time along the paper's line C0 -> Cf through the Type-2 locus, rest to
# rest, both drives at 0.3435 N·m. The robot is the file's kinematic tree (hinges q1,
# elbow_B, q2, elbow_D) closed at the tool point C by its connect equality; no
# closed-form inverse kinematics: the joints are solved by Newton's method inside the
# optimal-control problem (result.json: "kinematics"). The same minimum time to 1e-6.
schema_version: 1
mechanism:
  mjcf: ../examples/mjcf/five_bar.xml
  platform: C               # the site whose position is (x, y)
  actuated: [q1, q2]
  coordinates: [x, y]       # the working mode: the file's keyframe "crossing"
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
  condition_form: point
  start: {sd: 0.0, sdd: 0.0}
  end: {sd: 0.0, sdd: 0.0}
certification:
  samples: 4001
workspace:
  bounds: [[-0.5, 0.5], [-0.3, 0.55]]
  resolution: 120
