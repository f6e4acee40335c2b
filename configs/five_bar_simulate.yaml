# Forward simulation of the paper's 5R on its line C0 -> Cf: the check the paper made with
# ADAMS and its prototype (Fig. 13 and 14). Success: the platform ends in the planned
# assembly mode and stays within `tolerance` of the plan.
schema_version: 1
mechanism:
  name: five_bar
  options: {model: rigid_bodies}
path:
  kind: line
  start: [0.1, 0.345]
  goal: [-0.1, 0.145]
tolerance: 1.0e-3          # m
animate: true
runs:
  - name: paper_method_feedforward       # Fig. 14: the planned law, feed-forward only
    plan: {name: paper_method, kind: paper_method, duration: 2.0, crossing_time: 1.0, crossing_rate: 1.0}
  - name: quintic_saturated              # Fig. 13: the quintic (39), torques saturated
    plan: {name: paper_eq39, kind: polynomial, duration: 2.0, coefficients: [0, 0, 0, 1.25, -0.9375, 0.1875]}
    controller: {kind: feedforward, torque_limit: 0.3435}
  - name: paper_method_pd_mass_errors    # ±5 % link masses, joint PD on top
    plan: {name: paper_method, kind: paper_method, duration: 2.0, crossing_time: 1.0, crossing_rate: 1.0}
    controller: {kind: pd, kp: 50.0, kd: 5.0, torque_limit: 0.3435}
    parameter_errors: {m1: 0.05, m2: -0.05, m3: 0.05, m4: -0.05}
    torque_noise: 0.002
    seed: 7
  - name: passive_through_the_locus      # no torque: energy must be conserved
    plan: {name: paper_method, kind: paper_method, duration: 2.0, crossing_time: 1.0, crossing_rate: 1.0}
    passive: true
    start_time: 0.6
    duration: 1.0
workspace:
  bounds: [[-0.5, 0.5], [-0.3, 0.55]]
  resolution: 200
