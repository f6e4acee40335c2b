# Monte Carlo over the unknown payload at C: 100 seeded payloads uniform in 0-0.5 kg, each the
# true plant of both free-path plans made for its centre (five_bar_robust_monte_carlo.yaml,
# whose comment says which two solves to run first). study.json gives each plan's success
# rate (ends in the planned assembly mode within 1 mm of the plan) and its deviations.
schema_version: 1
command: simulate
base: five_bar_robust_monte_carlo.yaml
combine: zip
axes:
  - field: runs.robust.plant_payload
    samples: {distribution: uniform, low: 0.0, high: 0.5, count: 100, seed: 11}
  - field: runs.nominal.plant_payload
    samples: {distribution: uniform, low: 0.0, high: 0.5, count: 100, seed: 11}
collect:
  robust_success: runs.robust.success
  nominal_success: runs.nominal.success
  robust_deviation: runs.robust.max_deviation       # m
  nominal_deviation: runs.nominal.max_deviation     # m
