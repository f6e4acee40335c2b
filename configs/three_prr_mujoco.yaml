# The 3-PRR of configs/three_prr_mjcf.yaml replayed in MuJoCo, on the same MJCF file: the
# certified minimum-time plan and the paper's method, fed forward (no feedback). Success:
# the platform ends in the planned assembly mode within `tolerance` of the plan.
schema_version: 1
mechanism:
  mjcf: ../examples/mjcf/three_prr.xml
  platform: P
  actuated: [s1, s2, s3]
  coordinates: [x, y, yaw]
  characteristic_length: 0.1
path:
  kind: line
  start: [0.02, 0.01, -0.3]
  goal: [-0.02, 0.0, 0.35]
engine: mujoco
tolerance: 1.0e-3          # m (angles times the characteristic length)
animate: false
runs:
  - name: minimum_time_feedforward     # the certified plan of three_prr_mjcf.yaml
    plan: {name: minimum_time, kind: planned, config: three_prr_mjcf.yaml}
  - name: paper_method_feedforward
    plan: {name: paper_method, kind: paper_method, duration: 2.0, crossing_time: 1.0, crossing_rate: 1.0}
