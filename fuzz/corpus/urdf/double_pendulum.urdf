<?xml version="1.0"?>
<!-- A planar double pendulum for softplan-model's closed-form test (tests/urdf_double_pendulum.rs).
     Both joints turn about +y; at q = 0 the links hang straight down (-z).
     l1 = 0.8 m (joint 2 below joint 1), link 1: m1 = 1.3 kg, COM 0.35 m below joint 1,
     Iyy1 = 0.061 kg m^2 about the COM; link 2: m2 = 0.9 kg, COM 0.4 m below joint 2,
     Iyy2 = 0.045 kg m^2 about the COM (inertial frame turned about y, which keeps Iyy);
     the tip point is 0.9 m below joint 2. The second axis is given unnormalized on purpose. -->
<robot name="double_pendulum">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="5.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 -0.35" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.07" ixy="0" ixz="0" iyy="0.061" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 -0.4" rpy="0 0.3 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.045" iyz="0" izz="0.008"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="shoulder" type="continuous">
    <origin xyz="0 0 1.5" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="link1"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="elbow" type="revolute">
    <origin xyz="0 0 -0.8" rpy="0 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 2 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="5"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <origin xyz="0 0 -0.9" rpy="0 0 0"/>
    <parent link="link2"/>
    <child link="tip"/>
  </joint>
</robot>
