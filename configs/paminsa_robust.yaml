# PAMINSA's minimum-time line P0 -> Pf (configs/paminsa_min_time.yaml), robust over its
# counterweights m7 (+-3 %, the three as one) and its other link masses (+-5 %, together).
# PAMINSA is nearly balanced, so the gravity part of the condition is a small residue of large
# terms: its nominal plan fails with PD once m7 is off by +0.7 % (docs/paminsa.md). Without
# ocp.robust the plan keeps margin 0.022 over this box at a 1 ms controller period; 0.1 is
# reached at no cost in time, 0.3 is not (docs/robustness.md says why). The nodes' torques
# are not bounded at the box's vertices: at rest the heaviest vertex already needs 319.5 N of
# the vertical drive's 320 N.
schema_version: 1
mechanism:
  name: paminsa
path:
  kind: line
  start: [0.0, 0.0, -0.45, 0.0]   # P0: x, y, z (m), phi (rad)
  goal: [0.3, 0.0, -0.45, 0.0]    # Pf
initial_guess:
  name: paper_method
  kind: paper_method
  variable: x
  duration: 2.4
  crossing_time: 1.2
  crossing_rate: 0.2     # m/s
ocp:
  torque_limit: [30.0, 30.0, 30.0, 320.0]   # N·m (q1..q3), N (qv)
  objective: {time: 1.0}
  nodes: 100
  compile: true
  robust: {margin: 0.1, vertex_torques: false}
uncertainty:
  parameters:
    - {name: m7, select: "m7_*.mass", relative: 0.03}
    - name: links
      select: ["m2_*.mass", "m3_*.mass", "m4_*.mass", "m5_*.mass", "m8_*.mass", "m9_*.mass",
               "B*_*.mass"]
      relative: 0.05
  controller_period: 0.001
