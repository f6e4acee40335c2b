# The paper's method on the 5R over its two free choices: the crossing time t_s and the
# rate ds/dt at the crossing (the paper took t_s = 1 s, rate 1). Each case certifies the
# law of five_bar_paper.yaml's `paper_method` against a 0.5 N·m torque limit: where is it
# passable within the limit, and how large is its peak torque? A 7 × 7 grid; study.png
# maps the peak torques and the verdicts over it.
schema_version: 1
command: analyze
base: five_bar_paper.yaml
fixed:
  workspace: null
  torque_limit: 0.5               # N·m, both drives
  laws:
    - {name: paper_method, kind: paper_method, duration: 2.0, crossing_time: 1.0, crossing_rate: 1.0}
axes:
  - field: laws.paper_method.crossing_time      # s
    range: {start: 0.6, stop: 1.4, num: 7}
  - field: laws.paper_method.crossing_rate      # ds/dt at the crossing, 1/s
    range: {start: 0.4, stop: 1.6, num: 7}
collect:
  verdict: trajectories.paper_method.verdict
  peak_torque: trajectories.paper_method.peak_torque
  margin: trajectories.paper_method.margin
