<?xml version="1.0"?>
<!-- A 4-DOF chain with every supported joint type for softplan-model's tests: a prismatic slide,
     a continuous turret, a fixed bracket between two moving joints (folded into the next
     placement), a revolute lift about an unnormalized oblique axis, a prismatic extension along
     -z, a massive tool through a fixed joint (the tip), and side branches lumped into the turret:
     a fixed counterweight and a camera on a revolute pan joint (locked at zero). The root is a
     massless world link with a fixed mount. -->
<robot name="mixed_chain">
  <link name="world"/>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="10.0"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/>
    </inertial>
  </link>
  <link name="carriage">
    <inertial>
      <origin xyz="0.02 -0.01 0.04" rpy="0.1 0 0.2"/>
      <mass value="2.5"/>
      <inertia ixx="0.012" ixy="0.001" ixz="0" iyy="0.018" iyz="-0.0005" izz="0.02"/>
    </inertial>
  </link>
  <link name="turret">
    <inertial>
      <origin xyz="0.01 0.03 0.12" rpy="0 0.3 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.009" ixy="0" ixz="0.0008" iyy="0.011" iyz="0" izz="0.006"/>
    </inertial>
  </link>
  <link name="bracket">
    <inertial>
      <origin xyz="0 0.02 0.01"/>
      <mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0005"/>
    </inertial>
  </link>
  <link name="counterweight">
    <inertial>
      <origin xyz="-0.05 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="camera">
    <inertial>
      <origin xyz="0.03 0 0.01"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <link name="arm">
    <inertial>
      <origin xyz="0.15 0 0.02" rpy="0 0 0.1"/>
      <mass value="1.1"/>
      <inertia ixx="0.001" ixy="0" ixz="0.0002" iyy="0.009" iyz="0" izz="0.0095"/>
    </inertial>
  </link>
  <link name="rod">
    <inertial>
      <origin xyz="0 0 -0.1"/>
      <mass value="0.5"/>
      <inertia ixx="0.0017" ixy="0" ixz="0" iyy="0.0017" iyz="0" izz="0.00005"/>
    </inertial>
  </link>
  <link name="tool">
    <inertial>
      <origin xyz="0 0.01 -0.02" rpy="0.4 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0001"/>
    </inertial>
  </link>

  <joint name="mount" type="fixed">
    <origin xyz="0.1 0.2 0.0" rpy="0 0 0.3"/>
    <parent link="world"/>
    <child link="base_link"/>
  </joint>
  <joint name="slide" type="prismatic">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="carriage"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/>
  </joint>
  <joint name="turn" type="continuous">
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <parent link="carriage"/>
    <child link="turret"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="bracket_joint" type="fixed">
    <origin xyz="0.02 0 0.25" rpy="0.2 0 0"/>
    <parent link="turret"/>
    <child link="bracket"/>
  </joint>
  <joint name="counterweight_joint" type="fixed">
    <origin xyz="-0.1 0 0.1" rpy="0 0 0"/>
    <parent link="turret"/>
    <child link="counterweight"/>
  </joint>
  <joint name="camera_pan" type="revolute">
    <origin xyz="0 0.05 0.2" rpy="0 0 0.5"/>
    <parent link="turret"/>
    <child link="camera"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="lift" type="revolute">
    <origin xyz="0 0.03 0.02" rpy="0 -0.2 0"/>
    <parent link="bracket"/>
    <child link="arm"/>
    <axis xyz="0 1 1"/>
    <limit lower="-2" upper="2" effort="50" velocity="2"/>
  </joint>
  <joint name="extend" type="prismatic">
    <origin xyz="0.3 0 0" rpy="0.1 0.2 0.3"/>
    <parent link="arm"/>
    <child link="rod"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.3" effort="50" velocity="0.5"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <origin xyz="0 0 -0.2" rpy="0 0.5 0"/>
    <parent link="rod"/>
    <child link="tool"/>
  </joint>
</robot>
