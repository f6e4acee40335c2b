# Minimum time along the paper's line C0 -> Cf through the Type-2 locus, rest to rest,
# under one torque limit for both drives: the larger of the two joints' peak |tau| of the
# paper's-method polynomial (optsing analyze configs/five_bar_paper.yaml: 0.343497 N·m),
# to four significant digits.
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
  condition_form: point     # or lambda
  start: {sd: 0.0, sdd: 0.0}
  end: {sd: 0.0, sdd: 0.0}
certification:
  samples: 4001
workspace:
  bounds: [[-0.5, 0.5], [-0.3, 0.55]]
  resolution: 250
