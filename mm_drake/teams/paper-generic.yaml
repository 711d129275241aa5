# The paper's pair (section 6) as a description: robot 1 (3 links) at (0, 0), robot 2 (2 links)
# at (1, 0), horizontal plane. Their last links form the common link: robot 2's tip frame is
# robot 1's turned by 180 deg, so phi and lambda are the paper's phi1..phi3 and lambda1..3.
# True: the physical set that reproduces Table I "True" (mm_drake.paper.table_i.PHYSICAL_ARMS).
# Nominal: Table I "Estimated" as link-pair coefficients (A = [[c6, c5, c3], [c5, c4, c2],
# [c3, c2, c1]]): no physical arm with these link lengths has them (c2 != c3 while l1 = l2).
name: paper-generic
arms:
  - name: robot1
    base: [0.0, 0.0]
    start_deg: [90.0, -30.0, -120.0]
    links:
      - {length: 1.0, mass: 5.0, com: [0.5, 0.0], inertia: 0.418}
      - {length: 1.0, mass: 5.0, com: [0.5, 0.0], inertia: 0.418}
      - {length: 0.5, mass: 2.5, com: [0.25, 0.0], inertia: 0.15675}
  - name: robot2
    base: [1.0, 0.0]
    start_deg: [90.0, 30.0]
    links:
      - {length: 1.0, mass: 5.0, com: [0.5, 0.0], inertia: 0.418}
      - {length: 0.5, mass: 2.5, com: [0.25, 0.0], inertia: 0.15675}
object:
  grasps:
    - {arm: robot1, position: [0.0, 0.0], angle_deg: 0.0}
    - {arm: robot2, position: [0.0, 0.0], angle_deg: 180.0}
independent: [robot2.0, robot2.1]
nominal:
  arms:
    - coefficients:
        A: [[11.00, 8.30, 0.05], [8.30, 1.95, 0.40], [0.05, 0.40, 0.25]]
    - coefficients:
        A: [[5.50, 0.40], [0.40, 0.10]]
