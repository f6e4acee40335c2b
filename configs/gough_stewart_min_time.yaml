# Minimum time for the same turn, rest to rest, every leg force limited to the peak of
# the paper's-method law (optsing analyze configs/gough_stewart_paper.yaml), 4 digits.
schema_version: 1
mechanism:
  name: gough_stewart
path:                 # (px, py, pz, roll, pitch, yaw): m and rad; yaw 1.2 -> 1.9 rad
  kind: line          # turns the platform about its vertical axis through yaw = pi/2
  start: [0.0, 0.0, 0.5, 0.0, 0.0, 1.2]
  goal: [0.0, 0.0, 0.5, 0.0, 0.0, 1.9]
initial_guess:
  name: paper_method
  kind: paper_method
  duration: 0.8
  crossing_time: 0.3
  crossing_rate: 3.0
ocp:
  torque_limit: 863.2     # N, every leg
  objective: {time: 1.0}
  nodes: 60
  # The default 1e-7 weight of the jerk term suits the 5R's jerks (~10 /s^3); here they
  # reach ~1e4 /s^3 and 1e-7 would cost 37 % of the objective. 1e-12 costs 1e-4.
  jerk_regularization: 1.0e-12
certification:
  samples: 2001
