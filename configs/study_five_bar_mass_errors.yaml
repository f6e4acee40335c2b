# Monte Carlo over the 5R's link masses: the paper's-method plan (t_s = 1 s, rate 1),
# planned on the declared model, run on 40 plants whose four link masses are each off by
# a normal error of 5 % (seeded), under joint PD control within the 0.3435 N·m torque
# limit. Does the platform still cross the Type-2 locus and end in the planned assembly
# mode? study.json's statistics give the success rate; study.png the histograms.
schema_version: 1
command: simulate
base: five_bar_simulate.yaml
fixed:
  animate: false
  workspace: null
  runs:
    - name: pd_mass_errors
      plan: {name: paper_method, kind: paper_method, duration: 2.0, crossing_time: 1.0, crossing_rate: 1.0}
      controller: {kind: pd, kp: 50.0, kd: 5.0, torque_limit: 0.3435}
combine: zip
axes:
  - field: runs.pd_mass_errors.parameter_errors.m1
    samples: {distribution: normal, mean: 0.0, std: 0.05, count: 40, seed: 1}
  - field: runs.pd_mass_errors.parameter_errors.m2
    samples: {distribution: normal, mean: 0.0, std: 0.05, count: 40, seed: 2}
  - field: runs.pd_mass_errors.parameter_errors.m3
    samples: {distribution: normal, mean: 0.0, std: 0.05, count: 40, seed: 3}
  - field: runs.pd_mass_errors.parameter_errors.m4
    samples: {distribution: normal, mean: 0.0, std: 0.05, count: 40, seed: 4}
collect:
  success: runs.pd_mass_errors.success
  max_deviation: runs.pd_mass_errors.max_deviation       # m
  final_mode: runs.pd_mass_errors.final_assembly_mode
