# A planar 3-PRR given only as MJCF (examples/mjcf/three_prr.xml: no optsing declaration
# covers it), planned through its Type-2 locus: minimum time along a line that turns the
# platform from -0.3 to 0.35 rad (crossing where the three links' lines meet, near phi =
# 0), rest to rest, every carriage at 0.3092 N: the largest peak force of the paper's
# method on this line (optsing analyze: 0.30923 N), to four digits. The joints are
# Newton's method on the file's loops inside the optimal-control problem.
# optsing simulate configs/three_prr_mujoco.yaml replays the plan in MuJoCo.
schema_version: 1
mechanism:
  mjcf: ../examples/mjcf/three_prr.xml
  platform: P
  actuated: [s1, s2, s3]
  coordinates: [x, y, yaw]
  characteristic_length: 0.1   # m, the platform's circumradius (angles in deviations)
path:
  kind: line
  start: [0.02, 0.01, -0.3]
  goal: [-0.02, 0.0, 0.35]
initial_guess:
  name: paper_method
  kind: paper_method
  duration: 2.0
  crossing_time: 1.0
  crossing_rate: 1.0
ocp:
  torque_limit: 0.3092      # N, every carriage
  objective: {time: 1.0}
  nodes: 80
certification:
  samples: 4001
workspace:
  bounds: [[-0.12, 0.12], [-0.12, 0.12]]
  resolution: 80
