# The paper's 5R replayed in MuJoCo: its MJCF (problems/five_bar.py, five_bar_mjcf) is two
# hinge chains closed at C by an equality constraint, motors at A and E, RK4 at 0.1 ms.
# The same runs in `engine: descriptor` give the built-in engine's numbers beside these.
schema_version: 1
mechanism:
  name: five_bar
  options: {model: rigid_bodies}
path:
  kind: line
  start: [0.1, 0.345]
  goal: [-0.1, 0.145]
engine: mujoco
tolerance: 1.0e-3          # m
animate: false
runs:
  - name: minimum_time_feedforward       # the certified plan of five_bar_min_time.yaml
    plan: {name: minimum_time, kind: planned, config: five_bar_min_time.yaml}
  - name: paper_method_feedforward
    plan: {name: paper_method, kind: paper_method, duration: 2.0, crossing_time: 1.0, crossing_rate: 1.0}
  - name: quintic_saturated              # the quintic (39), torques clipped at 0.3435 N·m
    plan: {name: paper_eq39, kind: polynomial, duration: 2.0, coefficients: [0, 0, 0, 1.25, -0.9375, 0.1875]}
    controller: {kind: feedforward, torque_limit: 0.3435}
  - name: paper_method_pd_mass_errors    # ±5 % link masses in the MJCF, joint PD on top
    plan: {name: paper_method, kind: paper_method, duration: 2.0, crossing_time: 1.0, crossing_rate: 1.0}
    controller: {kind: pd, kp: 50.0, kd: 5.0, torque_limit: 0.3435}
    parameter_errors: {m1: 0.05, m2: -0.05, m3: 0.05, m4: -0.05}
