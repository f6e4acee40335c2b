# Monte Carlo over PAMINSA's counterweights: 100 seeded relative errors of m7, uniform in +-3 %,
# each the true plant of both plans (paminsa_robust_monte_carlo.yaml, whose comment says which
# two solves to run first). study.json gives each plan's success rate.
schema_version: 1
command: simulate
base: paminsa_robust_monte_carlo.yaml
combine: zip
axes:
  - field: runs.robust.parameter_errors.m_7
    samples: {distribution: uniform, low: -0.03, high: 0.03, count: 100, seed: 13}
  - field: runs.nominal.parameter_errors.m_7
    samples: {distribution: uniform, low: -0.03, high: 0.03, count: 100, seed: 13}
collect:
  robust_success: runs.robust.success
  nominal_success: runs.nominal.success
  robust_deviation: runs.robust.max_deviation       # m
  nominal_deviation: runs.nominal.max_deviation     # m
