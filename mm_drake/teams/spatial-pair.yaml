# Two 6-joint arms (mm_drake/models/arm6.urdf) facing each other across 1.5 m, holding a box
# (2 kg, 0.3 x 0.16 x 0.16 m) between their flanges, under gravity. The box rides on the left
# arm (grasp 0), whose 6 joints are independent: they set the box's pose. The right arm's 6
# joints close the chain (6 constraints: its grasp frame fixed on the box's +x face, position
# and orientation). The pose is symmetric under a half turn about the vertical through the box,
# so both arms start at the same joint angles. The nominal model (what the controller believes)
# scales each link's mass and rotational inertia by 0.6 to 1.5 (Table I errs by as much).
kind: spatial
name: spatial-pair
gravity: [0.0, 0.0, -9.81]
arms:
  - name: left
    model: ../models/arm6.urdf
    base: {xyz: [-0.75, 0.0, 0.0], rpy_deg: [0.0, 0.0, 0.0]}
    grasp: {xyz: [0.0, 0.0, 0.05], rpy_deg: [0.0, 0.0, 0.0]}
    start_deg: [0.0, 11.3, 100.0, 0.0, -21.3, 0.0]
    nominal:
      links:
        - {mass_factor: 1.3, inertia_factor: 0.6}
        - {mass_factor: 0.7, inertia_factor: 1.4}
        - {mass_factor: 1.25, inertia_factor: 0.75}
        - {mass_factor: 0.8, inertia_factor: 1.5}
        - {mass_factor: 1.4, inertia_factor: 0.7}
        - {mass_factor: 0.6, inertia_factor: 1.3}
  - name: right
    model: ../models/arm6.urdf
    base: {xyz: [0.75, 0.0, 0.0], rpy_deg: [0.0, 0.0, 180.0]}
    grasp: {xyz: [0.0, 0.0, 0.05], rpy_deg: [0.0, 0.0, 0.0]}
    start_deg: [0.0, 11.3, 100.0, 0.0, -21.3, 0.0]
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
