# Two Franka Emika Panda arms (example-robot-data's panda.urdf, unmodified: its massless
# panda_link8 and panda_hand_tcp frames ride on their links, the two prismatic finger joints are
# held open at 4 cm) facing each other across 1.5 m, holding a box (1 kg, 0.3 x 0.16 x 0.16 m)
# at their tool centre points (panda_hand_tcp), under gravity. 14 joints, 6 grasp constraints:
# 8 independent joints, the left arm's 7 (they set the box's pose and the left arm's elbow) and
# the right arm's joint 7 (right.6, its flange's roll). `mm-drake pose panda-pair --xyz 0 0 0.5
# --starts 60` gives the start pose and, for each choice of the right arm's independent joint,
# the smallest singular value of J1 there: right.6 0.195, right.1 0.217, right.5 0.097, right.0
# 0.071, right.2 to right.4 0.02 to 0.03 (near singular). The nominal model scales each link's
# mass and rotational inertia by 0.6 to 1.5.
kind: spatial
name: panda-pair
gravity: [0.0, 0.0, -9.81]
arms:
  - name: left
    model: package://example-robot-data/robots/panda_description/urdf/panda.urdf
    base: {xyz: [-0.75, 0.0, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
    grasp: {frame: panda_hand_tcp}
    start_deg: [77.345, -48.77, -68.507, -130.671, -156.0, 146.729, -21.297]
    hold:
      - {joint: panda_finger_joint1, position: 0.04}
      - {joint: panda_finger_joint2, position: 0.04}
    nominal:
      links:
        - {mass_factor: 1.3, inertia_factor: 0.6}
        - {mass_factor: 0.7, inertia_factor: 1.4}
        - {mass_factor: 1.25, inertia_factor: 0.75}
        - {mass_factor: 0.8, inertia_factor: 1.5}
        - {mass_factor: 1.4, inertia_factor: 0.7}
        - {mass_factor: 0.6, inertia_factor: 1.3}
        - {mass_factor: 1.2, inertia_factor: 0.8}
  - name: right
    model: package://example-robot-data/robots/panda_description/urdf/panda.urdf
    base: {xyz: [0.75, 0.0, 0.0], rpy_deg: [0.0, 0.0, 180.0]}
    grasp: {frame: panda_hand_tcp}
    start_deg: [87.712, 89.748, -109.919, -135.497, 153.988, 129.048, 152.665]
    hold:
      - {joint: panda_finger_joint1, position: 0.04}
      - {joint: panda_finger_joint2, position: 0.04}
    nominal:
      links:
        - {mass_factor: 0.75, inertia_factor: 1.3}
        - {mass_factor: 1.35, inertia_factor: 0.65}
        - {mass_factor: 0.7, inertia_factor: 1.25}
        - {mass_factor: 1.2, inertia_factor: 0.8}
        - {mass_factor: 0.65, inertia_factor: 1.4}
        - {mass_factor: 1.5, inertia_factor: 0.7}
        - {mass_factor: 0.8, inertia_factor: 1.2}
object:
  name: box
  size: [0.3, 0.16, 0.16]
  mass: 1.0
  com: [0.0, 0.0, 0.0]
  grasps:
    - {arm: left, xyz: [-0.15, 0.0, 0.0], rpy_deg: [0.0, 90.0, 0.0]}
    - {arm: right, xyz: [0.15, 0.0, 0.0], rpy_deg: [0.0, 90.0, 180.0]}
  nominal: {mass_factor: 0.5, inertia_factor: 0.6}
independent: [left.0, left.1, left.2, left.3, left.4, left.5, left.6, right.6]
