# Forward simulation of PAMINSA on the paper's line P0 -> Pf: what the paper's prototype
# showed (Section 4, Fig. 13 and 14). Success: the platform ends in the planned assembly
# mode and stays within `tolerance` of the plan (phi scaled by R_pl = 0.1 m). About 2 min
# per run on one core (the pantographs make the model large).
schema_version: 1
mechanism:
  name: paminsa
path:
  kind: line
  start: [0.0, 0.0, -0.45, 0.0]
  goal: [0.3, 0.0, -0.45, 0.0]
tolerance: 1.0e-3          # m
animate: true
runs:
  - name: two_piece_feedforward          # Fig. 14: the planned law, feed-forward only
    plan: {name: paper_method_two_piece, kind: paper_method, variable: x, pieces: 2, duration: 2.3, crossing_time: 2.0, crossing_rate: 0.05}
  - name: quintic_saturated              # Fig. 13: the fifth-order law, efforts saturated
    plan: {name: quintic, kind: quintic, duration: 2.4}
    controller: {kind: feedforward, torque_limit: [30.0, 30.0, 30.0, 320.0]}
  - name: two_piece_pd_payload_error     # the platform 5 % heavier, effort noise, joint PD
    plan: {name: paper_method_two_piece, kind: paper_method, variable: x, pieces: 2, duration: 2.3, crossing_time: 2.0, crossing_rate: 0.05}
    controller: {kind: pd, kp: [2000.0, 2000.0, 2000.0, 20000.0], kd: [100.0, 100.0, 100.0, 1000.0], torque_limit: [30.0, 30.0, 30.0, 320.0]}
    parameter_errors: {m_pl: 0.05, I_pl: 0.05}
    torque_noise: 0.05
    seed: 7
  - name: two_piece_pd_counterweight_error   # m_7 (3.08 kg) 5 % heavier: the gravity term of
    plan: {name: paper_method_two_piece, kind: paper_method, variable: x, pieces: 2, duration: 2.3, crossing_time: 2.0, crossing_rate: 0.05}
    controller: {kind: pd, kp: [2000.0, 2000.0, 2000.0, 20000.0], kd: [100.0, 100.0, 100.0, 1000.0], torque_limit: [30.0, 30.0, 30.0, 320.0]}
    parameter_errors: {m_7: 0.05}           # the condition is a near-cancellation (docs/paminsa.md)
workspace:
  bounds: [[-0.4, 0.4], [-0.4, 0.4]]
  axes: [0, 1]
  fixed: [0.0, 0.0, -0.45, 0.0]
  resolution: 120
