# The robust and the nominal free-path plans of the 5R (five_bar_robust_free_path.yaml and
# five_bar_robust_free_path_nominal.yaml, both made for a 0.25 kg payload at C), run on a
# plant carrying another payload (plant_payload, kg): feed-forward on the planner's model
# plus joint PD within the drives' 0.3435 N·m. The plans are read from the result.json files
# of the two solves, so write them first:
#   optsing solve configs/five_bar_robust_free_path.yaml --out results/five_bar_robust_free_path
#   optsing solve configs/five_bar_robust_free_path_nominal.yaml --out results/five_bar_robust_free_path_nominal
# study_five_bar_robust_monte_carlo.yaml samples the payload.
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
    plan: {kind: result, name: robust, file: ../results/five_bar_robust_free_path/result.json}
    controller: {kind: pd, kp: 50.0, kd: 5.0, torque_limit: 0.3435}
    plant_payload: 0.5
  - name: nominal
    plan: {kind: result, name: nominal, file: ../results/five_bar_robust_free_path_nominal/result.json}
    controller: {kind: pd, kp: 50.0, kd: 5.0, torque_limit: 0.3435}
    plant_payload: 0.5
