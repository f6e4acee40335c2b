# The 3-RPR replayed in MuJoCo: its MJCF (problems/planar_3dof.py, three_rpr_mjcf) is the
# platform on two slides and a hinge, three legs each a cylinder on a base hinge and a rod
# on the actuated slide, closed at the platform's joints by equality constraints. The
# minimum-time plan of three_rpr_min_time.yaml and the paper's method, fed forward;
# `engine: descriptor` gives the built-in engine's numbers.
schema_version: 1
mechanism:
  name: three_rpr
path:
  kind: line
  start: [0.03, 0.02, -0.35]
  goal: [-0.03, -0.01, 0.3]
engine: mujoco
tolerance: 1.0e-3          # m (phi scaled by the platform radius)
animate: false
runs:
  - name: minimum_time_feedforward
    plan: {name: minimum_time, kind: planned, config: three_rpr_min_time.yaml}
  - name: paper_method_feedforward
    plan: {name: paper_method, kind: paper_method, duration: 2.0, crossing_time: 1.0, crossing_rate: 1.0}
