# The 6-UPS Gough-Stewart platform turning about its vertical axis through its Type-2
# singular orientation (yaw = 90 deg; the singular motion is a screw: yaw with vertical
# translation, so the weight works along it). The condition there asks for a path
# acceleration of about 64 /s^2: the paper's method needs a fast crossing (0.3 s, 3 /s).
schema_version: 1
mechanism:
  name: gough_stewart
path:                 # (px, py, pz, roll, pitch, yaw): m and rad; yaw 1.2 -> 1.9 rad
  kind: line          # turns the platform about its vertical axis through yaw = pi/2
  start: [0.0, 0.0, 0.5, 0.0, 0.0, 1.2]
  goal: [0.0, 0.0, 0.5, 0.0, 0.0, 1.9]
laws:
  - name: quintic
    kind: quintic
    duration: 0.8
  - name: paper_method
    kind: paper_method
    duration: 0.8
    crossing_time: 0.3
    crossing_rate: 3.0
certification:
  samples: 2001
workspace:              # (px, py) at pz = 0.5, level, yaw = pi/2
  bounds: [[-0.15, 0.15], [-0.15, 0.15]]
  axes: [0, 1]
  fixed: [0.0, 0.0, 0.5, 0.0, 0.0, 1.5707963]
  resolution: 60
