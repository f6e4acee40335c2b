# The 5R read from its MJCF file, replayed in MuJoCo on the same file: the certified
# minimum-time plan of configs/five_bar_mjcf.yaml, the paper's method, and the quintic (39)
# with the torques clipped at 0.3435 N·m (it cannot cross: it fails), all fed forward.
# The same runs of the declared robot: configs/five_bar_mujoco.yaml.
schema_version: 1
mechanism:
  mjcf: ../examples/mjcf/five_bar.xml
  platform: C
  actuated: [q1, q2]
  coordinates: [x, y]
path:
  kind: line
  start: [0.1, 0.345]
  goal: [-0.1, 0.145]
engine: mujoco
tolerance: 1.0e-3          # m
animate: false
runs:
  - name: minimum_time_feedforward     # the certified plan of five_bar_mjcf.yaml
    plan: {name: minimum_time, kind: planned, config: five_bar_mjcf.yaml}
  - name: paper_method_feedforward
    plan: {name: paper_method, kind: paper_method, duration: 2.0, crossing_time: 1.0, crossing_rate: 1.0}
  - name: quintic_saturated
    plan: {name: paper_eq39, kind: polynomial, duration: 2.0, coefficients: [0, 0, 0, 1.25, -0.9375, 0.1875]}
    controller: {kind: feedforward, torque_limit: 0.3435}
