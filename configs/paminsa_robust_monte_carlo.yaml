# The m7-robust and the nominal minimum-time plans of PAMINSA (paminsa_robust_m7.yaml and
# paminsa_robust_m7_nominal.yaml) run on plants whose counterweights m7 are off by
# parameter_errors (relative), with a joint PD within the drives' limits, 10 times as stiff as
# configs/paminsa_simulate.yaml's: with its gains the heavier counterweights' static load alone
# leaves 0.7 mm of tracking error per % of m7, for both plans alike (docs/robustness.md). The plans are read from the two solves' result.json, so write them first:
#   optsing solve configs/paminsa_robust_m7.yaml --out results/paminsa_robust_m7
#   optsing solve configs/paminsa_robust_m7_nominal.yaml --out results/paminsa_robust_m7_nominal
# study_paminsa_robust_monte_carlo.yaml samples m7.
schema_version: 1
mechanism:
  name: paminsa
path:
  kind: line
  start: [0.0, 0.0, -0.45, 0.0]
  goal: [0.3, 0.0, -0.45, 0.0]
tolerance: 1.0e-3          # m
animate: false
runs:
  - name: robust
    plan: {kind: result, name: robust, file: ../results/paminsa_robust_m7/result.json}
    controller: {kind: pd, kp: [20000.0, 20000.0, 20000.0, 200000.0], kd: [300.0, 300.0, 300.0, 3000.0], torque_limit: [30.0, 30.0, 30.0, 320.0]}
    parameter_errors: {m_7: 0.03}
  - name: nominal
    plan: {kind: result, name: nominal, file: ../results/paminsa_robust_m7_nominal/result.json}
    controller: {kind: pd, kp: [20000.0, 20000.0, 20000.0, 200000.0], kd: [300.0, 300.0, 300.0, 3000.0], torque_limit: [30.0, 30.0, 30.0, 320.0]}
    parameter_errors: {m_7: 0.03}
