# The 5R's minimum time through the Type-2 crossing against the torque limit: the
# crossing of five_bar_min_time.yaml planned for 20 limits from 0.15 to 0.7 N·m (both
# drives), each plan certified on the fine grid. `optsing study` runs the cases on an
# embedded Dask cluster (one worker per core); run it again to resume.
schema_version: 1
command: solve
base: five_bar_min_time.yaml
fixed:
  workspace: null                    # no workspace map per case (the base's is for one plan)
axes:
  - field: ocp.torque_limit          # N·m
    range: {start: 0.15, stop: 0.7, num: 20}
collect:
  duration: duration                 # s, certified
  verdict: certificate.verdict
  peak_torque: certificate.peak_torque
  iterations: iterations
