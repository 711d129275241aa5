<?xml version="1.0"?>
<!-- arm6: a 6-joint arm written for mm_drake (simple shapes, plausible masses and inertias).
     In the zero pose the arm points straight up (+z). Joints: 1 shoulder pan (z), 2 shoulder
     lift (y), 3 elbow (y), 4 wrist roll (z), 5 wrist pitch (y), 6 flange roll (z). Upper arm
     0.40 m, forearm 0.32 m, wrist 0.10 + 0.08 m, flange 0.05 m; 12.7 kg moving. Inertias are
     those of the solid shapes drawn, about the centres of mass (kg m^2). The grasp frame is not
     part of the model: a description places it on link6. -->
<robot name="arm6">
  <material name="orange"><color rgba="0.95 0.55 0.10 1"/></material>
  <material name="dark"><color rgba="0.15 0.15 0.15 1"/></material>
  <material name="grey"><color rgba="0.6 0.6 0.62 1"/></material>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.0114333" ixy="0" ixz="0" iyy="0.0114333" iyz="0" izz="0.0162"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.1"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.010075" ixy="0" ixz="0" iyy="0.010075" iyz="0" izz="0.00735"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.16"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.01 0 0.19" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.0480958" ixy="0" ixz="0" iyy="0.0480958" iyz="0" izz="0.00285833"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.4"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.055" length="0.1"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0 0.005 0.15" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.0220833" ixy="0" ixz="0" iyy="0.0220833" iyz="0" izz="0.0015"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.16" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.32"/></geometry>
      <material name="orange"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.00200938" ixy="0" ixz="0" iyy="0.00200938" iyz="0" izz="0.00151875"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.1"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00112" ixy="0" ixz="0" iyy="0.00112" iyz="0" izz="0.00096"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.08"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.04" length="0.09"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00104167" ixy="0" ixz="0" iyy="0.00104167" iyz="0" izz="0.00166667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.05"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="150" velocity="2.5"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.16" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.1817" upper="2.1817" effort="150" velocity="2.5"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6180" upper="2.6180" effort="100" velocity="3"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.32" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="30" velocity="4"/>
  </joint>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.1817" upper="2.1817" effort="30" velocity="4"/>
  </joint>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="20" velocity="5"/>
  </joint>
</robot>
