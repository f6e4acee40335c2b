# The planar 3-RRR (actuated base revolutes): the paper's kind of laws on a line through
# its Type-2 locus (the three distal links' lines concurrent). `optsing analyze` certifies each.
schema_version: 1
mechanism:
  name: three_rrr
path:                 # (x, y, phi): m, m, rad; the line crosses its Type-2 locus (the three distal links' lines concurrent)
  kind: line
  start: [0.02, 0.01, 0.3]
  goal: [-0.02, 0.0, 0.9]
laws:
  - name: quintic
    kind: quintic
    duration: 2.0
  - name: paper_method
    kind: paper_method
    source: "the paper's eqs. (29)-(37) applied to this path, with the derived condition"
    duration: 2.0
    crossing_time: 1.0
    crossing_rate: 1.0
workspace:
  bounds: [[-0.3, 0.3], [-0.3, 0.3]]
  axes: [0, 1]
  fixed: [0.0, 0.0, 0.634]
  resolution: 150
