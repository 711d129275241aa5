# Rethink Robotics' Baxter (example-robot-data's baxter.urdf, unmodified): both 7-joint arms from
# the one model, on its torso welded to the world, holding a box (1 kg, 0.16 x 0.3 x 0.16 m) in
# front of the robot between the two grippers' tips (left_gripper, right_gripper), under
# gravity. The head's pan joint and the four finger joints (prismatic, two of them mimic tags)
# are held at 0. 14 joints, 6 grasp constraints, 8 independent joints: the left arm's 7 and the
# right arm's upper-arm roll (right.2, Baxter's e0): `mm-drake pose` prints the smallest singular
# value of J1 for each choice of the right arm's independent joint, and right.4 (0.156) and
# right.2 (0.154) are the best at the start (right.1 0.146, right.3 0.0068). The start pose is
# `mm-drake pose baxter --xyz 0.7 0 0.45 --starts 40`'s: the box 0.1 m nearer and 0.15 m higher
# than before, because at the earlier 0.8 0 0.3 the shoulders (left.1, right.1, Baxter's s1)
# needed 56 N m against their URDF effort limit of 50 N m just to hold the arms and the box
# (ROBOTS.md); here the largest share of a limit is 0.86 over the task. The nominal model scales
# each link's mass and rotational inertia by 0.6 to 1.5.
kind: spatial
name: baxter
gravity: [0.0, 0.0, -9.81]
arms:
  - name: left
    model: package://example-robot-data/robots/baxter_description/urdf/baxter.urdf
    base: {xyz: [0.0, 0.0, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
    grasp: {frame: left_gripper}
    start_deg: [11.245, -28.781, -60.514, 71.453, -38.495, 87.710, -165.164]
    hold:
      - {joint: head_pan, position: 0.0}
      - {joint: l_gripper_l_finger_joint, position: 0.0}
      - {joint: l_gripper_r_finger_joint, position: 0.0}
      - {joint: r_gripper_l_finger_joint, position: 0.0}
      - {joint: r_gripper_r_finger_joint, position: 0.0}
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
    shares: left
    grasp: {frame: right_gripper}
    start_deg: [-13.834, 10.962, 110.219, 70.645, -19.526, 82.720, -164.977]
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
  size: [0.16, 0.3, 0.16]
  mass: 1.0
  com: [0.0, 0.0, 0.0]
  grasps:
    - {arm: left, xyz: [0.0, 0.15, 0.0], rpy_deg: [90.0, 0.0, 0.0]}
    - {arm: right, xyz: [0.0, -0.15, 0.0], rpy_deg: [-90.0, 0.0, 0.0]}
  nominal: {mass_factor: 0.5, inertia_factor: 0.6}
independent: [left.0, left.1, left.2, left.3, left.4, left.5, left.6, right.2]
