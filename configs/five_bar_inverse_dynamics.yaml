# The paper's 5R (Briot & Arakelian, Section 3.1) on its straight line C0 -> Cf,
# with the paper's two time laws. `optsing inverse-dynamics` samples the joint
# motion and the torques; it does not certify the crossing.
schema_version: 1
mechanism:
  name: five_bar
  options: {model: rigid_bodies}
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
    source: "paper eq. (39), as printed (the rest-to-rest quintic over 2 s)"
    duration: 2.0
    coefficients: [0, 0, 0, 1.25, -0.9375, 0.1875]
samples: 401
