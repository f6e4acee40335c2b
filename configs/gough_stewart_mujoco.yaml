# The Gough-Stewart platform replayed in MuJoCo: its MJCF (problems/gough_stewart.py,
# gough_stewart_mjcf) is the platform a free body, six legs each a cylinder on a U joint
# with the rod on the actuated slide, closed onto the platform by equality constraints.
# The minimum-time plan of gough_stewart_min_time.yaml, fed forward; `engine: descriptor`
# gives the built-in engine's numbers.
schema_version: 1
mechanism:
  name: gough_stewart
path:
  kind: line
  start: [0.0, 0.0, 0.5, 0.0, 0.0, 1.2]
  goal: [0.0, 0.0, 0.5, 0.0, 0.0, 1.9]
engine: mujoco
tolerance: 1.0e-3          # m (angles scaled by the platform radius)
animate: false
runs:
  - name: minimum_time_feedforward
    plan: {name: minimum_time, kind: planned, config: gough_stewart_min_time.yaml}
  - name: paper_method_feedforward
    plan: {name: paper_method, kind: paper_method, duration: 0.8, crossing_time: 0.3, crossing_rate: 3.0}
