# Minimum time on the same line, rest to rest, the drives limited to the peak of the
# paper's-method law (optsing analyze configs/three_rrr_paper.yaml), 4 significant digits.
schema_version: 1
mechanism:
  name: three_rrr
path:                 # (x, y, phi): m, m, rad; the line crosses its Type-2 locus (the three distal links' lines concurrent)
  kind: line
  start: [0.02, 0.01, 0.3]
  goal: [-0.02, 0.0, 0.9]
initial_guess:
  name: paper_method
  kind: paper_method
  duration: 2.0
  crossing_time: 1.0
  crossing_rate: 1.0
ocp:
  torque_limit: 0.09067     # N·m, every drive
  objective: {time: 1.0}
  nodes: 100
