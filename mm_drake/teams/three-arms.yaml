# Three planar 3-link arms holding one bar (1.4 m, 1 kg) in a horizontal plane. The bar has 3
# degrees of freedom, so 3 of the 9 joints are independent: the left arm's, which carries the
# bar; the middle and right arms' 6 joints close the chain (6 constraints: each of their tips
# fixed on the bar, position and angle). Every arm's last link meets the bar at right angles.
# The nominal model (what the controller believes) errs by 20-60 % on each inertial value.
name: three-arms
arms:
  - name: left
    base: [-0.6164, 0.0]
    start_deg: [80.0, 30.0, -20.0]
    links:
      - {length: 0.7, mass: 3.0, com: [0.35, 0.0], inertia: 0.1225}
      - {length: 0.6, mass: 2.0, com: [0.30, 0.0], inertia: 0.06}
      - {length: 0.3, mass: 1.0, com: [0.15, 0.0], inertia: 0.0075}
  - name: middle
    base: [0.0836, 0.0]
    start_deg: [80.0, 30.0, -20.0]
    links:
      - {length: 0.7, mass: 3.5, com: [0.30, 0.0], inertia: 0.15}
      - {length: 0.6, mass: 2.2, com: [0.32, 0.0], inertia: 0.07}
      - {length: 0.3, mass: 0.8, com: [0.14, 0.0], inertia: 0.006}
  - name: right
    base: [0.6164, 0.0]
    start_deg: [100.0, -30.0, 20.0]
    links:
      - {length: 0.7, mass: 2.8, com: [0.36, 0.0], inertia: 0.11}
      - {length: 0.6, mass: 1.8, com: [0.28, 0.0], inertia: 0.055}
      - {length: 0.3, mass: 1.2, com: [0.16, 0.0], inertia: 0.009}
object:
  mass: 1.0
  com: [0.0, 0.0]
  inertia: 0.16
  grasps:
    - {arm: left, position: [-0.7, 0.0], angle_deg: 90.0}
    - {arm: middle, position: [0.0, 0.0], angle_deg: 90.0}
    - {arm: right, position: [0.7, 0.0], angle_deg: 90.0}
independent: [left.0, left.1, left.2]
nominal:
  arms:
    - links:
        - {mass: 2.0, com: [0.28, 0.0], inertia: 0.18}
        - {mass: 3.0, com: [0.22, 0.0], inertia: 0.035}
        - {mass: 0.6, com: [0.20, 0.0], inertia: 0.012}
    - links:
        - {mass: 4.9, com: [0.38, 0.0], inertia: 0.09}
        - {mass: 1.4, com: [0.40, 0.0], inertia: 0.11}
        - {mass: 1.2, com: [0.08, 0.0], inertia: 0.003}
    - links:
        - {mass: 1.9, com: [0.27, 0.0], inertia: 0.16}
        - {mass: 2.7, com: [0.20, 0.0], inertia: 0.03}
        - {mass: 0.7, com: [0.22, 0.0], inertia: 0.015}
  object: {mass: 0.4, com: [0.10, 0.0], inertia: 0.06}
