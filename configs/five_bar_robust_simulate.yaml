# The robust and the nominal minimum-time plans of the 5R (configs/five_bar_robust.yaml and
# five_bar_robust_nominal.yaml, both made for a 0.25 kg payload at C) run on a plant that
# carries another payload (plant_payload, kg), feed-forward on the planner's model plus joint
# PD within the torque limit. study_five_bar_robust_monte_carlo.yaml samples the payload.
schema_version: 1
mechanism:
  name: five_bar
  options: {model: rigid_bodies}
  payload: {mass: 0.25}      # the planner's model: the box centre
path:
  kind: line
  start: [0.1, 0.345]
  goal: [-0.1, 0.145]
tolerance: 1.0e-3            # m
animate: false
runs:
  - name: robust
    plan: {kind: planned, name: robust, config: five_bar_robust.yaml}
    controller: {kind: pd, kp: 50.0, kd: 5.0, torque_limit: 0.3435}
    plant_payload: 0.5
  - name: nominal
    plan: {kind: planned, name: nominal, config: five_bar_robust_nominal.yaml}
    controller: {kind: pd, kp: 50.0, kd: 5.0, torque_limit: 0.3435}
    plant_payload: 0.5
