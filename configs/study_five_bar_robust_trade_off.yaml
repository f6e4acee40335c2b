# The 5R's trade-off between duration and robustness: the minimum-time plan along the paper's
# line for a payload of 0 to 0.5 kg at C (five_bar_robust.yaml), for margins from 0.05 to 2 of
# the box at a 1 ms controller period. study.png draws the duration and the certified margin
# against the margin asked (docs/robustness.md has the table).
schema_version: 1
command: solve
base: five_bar_robust.yaml
fixed:
  workspace: null
axes:
  - field: ocp.robust.margin
    values: [0.05, 0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0]
collect:
  duration: duration                    # s
  margin: robustness.margin
  robust: robustness.robust
  worst_k: robustness.crossings.0.worst_singular_coefficient   # N·m·s, per drive
