# The paper's 5R (Briot & Arakelian, Section 3.1): the straight line C0 -> Cf through
# the Type-2 locus, and the paper's laws on it. `optsing analyze` certifies each.
schema_version: 1
mechanism:
  name: five_bar
  options: {model: rigid_bodies}   # or point_masses: the paper's eqs. (12)-(13)
path:
  kind: line
  start: [0.1, 0.345]   # C0, m
  goal: [-0.1, 0.145]   # Cf, m
laws:
  - name: paper_eq38
    kind: polynomial
    source: "paper eq. (38), as printed"
    duration: 2.0
    coefficients: [0, 0, 0, -0.25851, 3.84228, -5.72792, 3.58909, -1.07101, 0.12606]
  - name: paper_eq39
    kind: polynomial
    source: "paper eq. (39), as printed: the rest-to-rest quintic over 2 s"
    duration: 2.0
    coefficients: [0, 0, 0, 1.25, -0.9375, 0.1875]
  - name: paper_method
    kind: paper_method
    source: "paper eqs. (29)-(37), rebuilt with the derived condition and crossing"
    duration: 2.0
    crossing_time: 1.0    # s, the paper's t_s = 1 s
    crossing_rate: 1.0    # ds/dt at the crossing, the paper's eq. (34)
certification:
  samples: 4001
  bounded_tolerance: 1.0e-6
  limit_tolerance: 1.0e-3
  window: 0.01
workspace:
  bounds: [[-0.5, 0.5], [-0.3, 0.55]]   # x, y ranges, m
  resolution: 300
