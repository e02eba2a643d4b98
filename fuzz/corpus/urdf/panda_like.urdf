<?xml version="1.0"?>
<!-- A 7-DOF arm with the Franka Panda's joint placements (its DH geometry) and realistic
     inertias written for softplan-model's tests (not Franka's data). A gripper hangs off the last
     link through fixed joints: link8 (massless), the hand, and two prismatic fingers (a side
     branch, locked at their zero position by the loader); a massless TCP link and a cable box on
     link4 (fixed) are lumped too. The default tip is panda_hand. -->
<robot name="panda_like">
  <link name="panda_link0">
    <inertial>
      <origin xyz="-0.041 0 0.05"/>
      <mass value="2.9"/>
      <inertia ixx="0.008" ixy="0" ixz="0.001" iyy="0.011" iyz="0" izz="0.010"/>
    </inertial>
  </link>
  <link name="panda_link1">
    <inertial>
      <origin xyz="0.0039 0.0021 -0.0476" rpy="0 0 0"/>
      <mass value="4.970"/>
      <inertia ixx="0.0370" ixy="-0.00014" ixz="0.00068" iyy="0.0361" iyz="0.0019" izz="0.0090"/>
    </inertial>
  </link>
  <link name="panda_link2">
    <inertial>
      <origin xyz="-0.0031 -0.0287 0.0034" rpy="0 0 0"/>
      <mass value="0.646"/>
      <inertia ixx="0.0080" ixy="-0.00039" ixz="0.00010" iyy="0.0028" iyz="0.00071" izz="0.0083"/>
    </inertial>
  </link>
  <link name="panda_link3">
    <inertial>
      <origin xyz="0.0275 0.0393 -0.0666" rpy="0.1 -0.2 0.3"/>
      <mass value="3.228"/>
      <inertia ixx="0.0375" ixy="-0.0048" ixz="-0.0044" iyy="0.0361" iyz="-0.0041" izz="0.0108"/>
    </inertial>
  </link>
  <link name="panda_link4">
    <inertial>
      <origin xyz="-0.0532 0.1047 0.0275" rpy="0 0 0"/>
      <mass value="3.587"/>
      <inertia ixx="0.0259" ixy="0.0078" ixz="-0.0013" iyy="0.0197" iyz="0.0081" izz="0.0286"/>
    </inertial>
  </link>
  <link name="panda_link4_cable_box">
    <inertial>
      <origin xyz="0.01 0 0.02" rpy="0 0 0"/>
      <mass value="0.21"/>
      <inertia ixx="0.00012" ixy="0" ixz="0" iyy="0.00009" iyz="0" izz="0.00007"/>
    </inertial>
  </link>
  <link name="panda_link5">
    <inertial>
      <origin xyz="-0.0117 0.0425 -0.1064" rpy="0 0 0"/>
      <mass value="1.225"/>
      <inertia ixx="0.0356" ixy="-0.0021" ixz="0.0002" iyy="0.0294" iyz="-0.0040" izz="0.0087"/>
    </inertial>
  </link>
  <link name="panda_link6">
    <inertial>
      <origin xyz="0.0601 -0.0141 -0.0105" rpy="0 0 0"/>
      <mass value="1.666"/>
      <inertia ixx="0.0020" ixy="0.0001" ixz="-0.0012" iyy="0.0043" iyz="-0.0003" izz="0.0054"/>
    </inertial>
  </link>
  <link name="panda_link7">
    <inertial>
      <origin xyz="0.0103 0.0041 0.0790" rpy="0 0 0.4"/>
      <mass value="0.735"/>
      <inertia ixx="0.0125" ixy="-0.0004" ixz="-0.0012" iyy="0.0100" iyz="-0.0007" izz="0.0048"/>
    </inertial>
  </link>
  <link name="panda_link8"/>
  <link name="panda_hand">
    <inertial>
      <origin xyz="-0.01 0 0.03" rpy="0 0 0.1"/>
      <mass value="0.73"/>
      <inertia ixx="0.0010" ixy="0" ixz="0" iyy="0.0025" iyz="0" izz="0.0017"/>
    </inertial>
  </link>
  <link name="panda_hand_tcp"/>
  <link name="panda_leftfinger">
    <inertial>
      <origin xyz="0 0.0145 0.022" rpy="0.2 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="0.0000024" ixy="0" ixz="0" iyy="0.0000024" iyz="0" izz="0.0000010"/>
    </inertial>
  </link>
  <link name="panda_rightfinger">
    <inertial>
      <origin xyz="0 -0.0145 0.022" rpy="-0.2 0 0"/>
      <mass value="0.015"/>
      <inertia ixx="0.0000024" ixy="0" ixz="0" iyy="0.0000024" iyz="0" izz="0.0000010"/>
    </inertial>
  </link>

  <joint name="panda_joint1" type="revolute">
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint2" type="revolute">
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint3" type="revolute">
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint4" type="revolute">
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_link4_cable_box_joint" type="fixed">
    <origin xyz="-0.03 0.05 0.06" rpy="0 0.5 0"/>
    <parent link="panda_link4"/>
    <child link="panda_link4_cable_box"/>
  </joint>
  <joint name="panda_joint5" type="revolute">
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint6" type="revolute">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint7" type="revolute">
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint8" type="fixed">
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
  </joint>
  <joint name="panda_hand_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
  </joint>
  <joint name="panda_hand_tcp_joint" type="fixed">
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
    <parent link="panda_hand"/>
    <child link="panda_hand_tcp"/>
  </joint>
  <joint name="panda_finger_joint1" type="prismatic">
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.04" effort="100" velocity="0.2"/>
  </joint>
  <joint name="panda_finger_joint2" type="prismatic">
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <parent link="panda_hand"/>
    <child link="panda_rightfinger"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.04" effort="100" velocity="0.2"/>
    <mimic joint="panda_finger_joint1"/>
  </joint>
</robot>
