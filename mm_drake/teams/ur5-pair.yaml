# Two Universal Robots UR5 arms (example-robot-data's ur5_robot.urdf, unmodified: its world link
# is placed by the base pose, its massless ee_link, base and tool0 frames ride on their links)
# facing each other across 1.2 m, holding a box (2 kg, 0.3 x 0.16 x 0.16 m) between their tool
# flanges (tool0), under gravity. The box rides on the left arm (grasp 0), whose 6 joints are
# independent: they set the box's pose. The right arm's 6 joints close the chain (6 constraints).
# The pose is symmetric under a half turn about the vertical through the box, so both arms start
# at the same joint angles: the left arm's are `mm-drake pose ur5-pair --xyz 0 0 0.45`'s
# (smallest singular value of J1 0.225; the right arm it prints is another branch of the same
# value, the mirror image of the left arm is used here). The nominal model scales each link's
# mass and rotational inertia by 0.6 to 1.5.
kind: spatial
name: ur5-pair
gravity: [0.0, 0.0, -9.81]
arms:
  - name: left
    model: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
    base: {xyz: [-0.6, 0.0, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
    grasp: {frame: tool0}
    start_deg: [-162.732, -88.98, -114.892, 23.872, 72.732, 90.0]
    nominal:
      links:
        - {mass_factor: 1.3, inertia_factor: 0.6}
        - {mass_factor: 0.7, inertia_factor: 1.4}
        - {mass_factor: 1.25, inertia_factor: 0.75}
        - {mass_factor: 0.8, inertia_factor: 1.5}
        - {mass_factor: 1.4, inertia_factor: 0.7}
        - {mass_factor: 0.6, inertia_factor: 1.3}
  - name: right
    model: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
    base: {xyz: [0.6, 0.0, 0.0], rpy_deg: [0.0, 0.0, 180.0]}
    grasp: {frame: tool0}
    start_deg: [-162.732, -88.98, -114.892, 23.872, 72.732, 90.0]
    nominal:
      links:
        - {mass_factor: 0.75, inertia_factor: 1.3}
        - {mass_factor: 1.35, inertia_factor: 0.65}
        - {mass_factor: 0.7, inertia_factor: 1.25}
        - {mass_factor: 1.2, inertia_factor: 0.8}
        - {mass_factor: 0.65, inertia_factor: 1.4}
        - {mass_factor: 1.5, inertia_factor: 0.7}
object:
  name: box
  size: [0.3, 0.16, 0.16]
  mass: 2.0
  com: [0.0, 0.0, 0.0]
  grasps:
    - {arm: left, xyz: [-0.15, 0.0, 0.0], rpy_deg: [0.0, 90.0, 0.0]}
    - {arm: right, xyz: [0.15, 0.0, 0.0], rpy_deg: [0.0, 90.0, 180.0]}
  nominal: {mass_factor: 0.5, inertia_factor: 0.6}
independent: [left.0, left.1, left.2, left.3, left.4, left.5]
