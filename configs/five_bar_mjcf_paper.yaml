# The paper's laws on its 5R, the robot read from its MJCF file (as configs/five_bar_mjcf.yaml):
# `optsing analyze` certifies each, as configs/five_bar_paper.yaml does for the declared
# robot. The crossing and the condition come from the file's tree: the Type-2 test is on
# the closure's passive Jacobian (elbow_B, elbow_D with q1, q2 held), so each crossing's
# residual is the condition along the passive joints' null vector t_p (other units than
# the declared robot's platform direction; its zeros are the same).
schema_version: 1
mechanism:
  mjcf: ../examples/mjcf/five_bar.xml
  platform: C
  actuated: [q1, q2]
  coordinates: [x, y]
path:
  kind: line
  start: [0.1, 0.345]   # C0, m
  goal: [-0.1, 0.145]   # Cf, m
laws:
  - name: paper_eq39
    kind: polynomial
    source: "paper eq. (39), as printed: the rest-to-rest quintic over 2 s"
    duration: 2.0
    coefficients: [0, 0, 0, 1.25, -0.9375, 0.1875]
  - name: paper_method
    kind: paper_method
    source: "paper eqs. (29)-(37), rebuilt with the derived condition and crossing"
    duration: 2.0
    crossing_time: 1.0
    crossing_rate: 1.0
certification:
  samples: 4001
workspace:
  bounds: [[-0.5, 0.5], [-0.3, 0.55]]
  resolution: 120
