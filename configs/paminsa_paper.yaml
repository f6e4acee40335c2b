# The paper's PAMINSA (Briot & Arakelian, Section 3.2): the platform point moves from
# P0 = (0, 0) to Pf = (0.3, 0) at z = -0.45 m, phi = 0, and crosses the Type-2 circle of
# eq. (40) at Ps = (0.25, 0). The paper's laws x(t) (m) on that line, each certified by
# `optsing analyze`. Its printed eq. (61) (degree 8) is rounded past use (x(2 s) = 1.52 m,
# DESIGN.md 7) and is rebuilt instead (paper_method_degree8).
schema_version: 1
mechanism:
  name: paminsa
  options: {L_c: 0.0}   # the offset of the joints 5 above P: not given by the paper
path:
  kind: line
  start: [0.0, 0.0, -0.45, 0.0]   # P0: x, y, z (m), phi (rad)
  goal: [0.3, 0.0, -0.45, 0.0]    # Pf
laws:
  - name: paper_eq66
    kind: polynomial
    variable: x
    source: "paper eq. (66), as printed (rounded: it ends at 0.2859 m, not at rest)"
    duration: 2.4
    coefficients: [0, 0, 0, 0.217, -0.137, 0.023]
  - name: quintic
    kind: quintic
    source: "the rest-to-rest quintic over 2.4 s that eq. (66) rounds"
    duration: 2.4
  - name: paper_method_degree8
    kind: paper_method
    variable: x
    source: "paper eqs. (52)-(61): one degree-8 law, with the derived condition"
    duration: 2.4
    crossing_time: 2.0      # s, eq. (54)
    crossing_rate: 0.05     # m/s, eq. (59)
  - name: paper_method_two_piece
    kind: paper_method
    variable: x
    pieces: 2
    source: "paper eqs. (52)-(60), (62)-(63): two degree-6 pieces, zero jerk at the crossing, t_f = 2.3 s, with the derived condition"
    duration: 2.3
    crossing_time: 2.0
    crossing_rate: 0.05
  - name: paper_eq62_63
    kind: piecewise_polynomial
    variable: x
    source: "paper eqs. (62)-(63) as printed: x_s b_i and (x_f - x_s) c_i, at rest at t_f = 2.3 s (DESIGN.md 7)"
    breaks: [0.0, 2.0, 2.3]
    pieces:
      - [0, 0, 0, -0.825825, 1.27614, -0.6130175, 0.09461]                  # 0.25 (b3..b6)
      - [0.25, 0.05, -0.6629145, 0, 118.26836, -597.653618, 807.9380785]   # 0.25 + 0.05 (c1..c6)
certification:
  samples: 4001
workspace:              # the (x, y) plane at z = -0.45 m, phi = 0 (the paper's Fig. 8-9)
  bounds: [[-0.5, 0.5], [-0.5, 0.5]]
  axes: [0, 1]
  fixed: [0.0, 0.0, -0.45, 0.0]
  resolution: 200
