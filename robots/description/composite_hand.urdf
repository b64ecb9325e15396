<?xml version="1.0"?>
<!-- The composite hand of Deng et al. (2019): two parallel fingers on a palm and, between them, a
     suction cup on a 75 mm pneumatic push rod.  Frames are in metres, z along the hand axis
     (pointing away from the wrist).  It is joined to the arm's tool0 by robots/description. -->
<robot name="composite_hand">
  <material name="hand_grey"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="finger_dark"><color rgba="0.15 0.15 0.17 1"/></material>
  <material name="cup_blue"><color rgba="0.15 0.35 0.85 1"/></material>

  <link name="hand_palm">
    <visual><origin xyz="0 0 0.015"/><geometry><box size="0.14 0.05 0.03"/></geometry><material name="hand_grey"/></visual>
    <collision><origin xyz="0 0 0.015"/><geometry><box size="0.14 0.05 0.03"/></geometry></collision>
    <inertial><origin xyz="0 0 0.015"/><mass value="0.6"/>
      <inertia ixx="0.000170" iyy="0.001025" izz="0.001105" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>

  <!-- Fingers: each joint value is half the opening (pad inner face at x = +/- value). -->
  <joint name="finger_left_joint" type="prismatic">
    <parent link="hand_palm"/><child link="finger_left"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.055" effort="60" velocity="0.15"/>
  </joint>
  <link name="finger_left">
    <visual><origin xyz="0.006 0 0.0675"/><geometry><box size="0.012 0.03 0.045"/></geometry><material name="finger_dark"/></visual>
    <collision><origin xyz="0.006 0 0.0675"/><geometry><box size="0.012 0.03 0.045"/></geometry></collision>
    <inertial><origin xyz="0.006 0 0.0675"/><mass value="0.08"/>
      <inertia ixx="0.0000195" iyy="0.0000145" izz="0.0000070" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="hand_palm"/><child link="finger_right"/>
    <origin xyz="0 0 0"/><axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.055" effort="60" velocity="0.15"/>
  </joint>
  <link name="finger_right">
    <visual><origin xyz="-0.006 0 0.0675"/><geometry><box size="0.012 0.03 0.045"/></geometry><material name="finger_dark"/></visual>
    <collision><origin xyz="-0.006 0 0.0675"/><geometry><box size="0.012 0.03 0.045"/></geometry></collision>
    <inertial><origin xyz="-0.006 0 0.0675"/><mass value="0.08"/>
      <inertia ixx="0.0000195" iyy="0.0000145" izz="0.0000070" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>

  <!-- Push rod with the suction cup: cup face at z = 0.040 retracted, 0.115 fully extended. -->
  <joint name="rod_joint" type="prismatic">
    <parent link="hand_palm"/><child link="rod"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.075" effort="30" velocity="0.3"/>
  </joint>
  <link name="rod">
    <visual><origin xyz="0 0 0.0175"/><geometry><cylinder radius="0.006" length="0.035"/></geometry><material name="hand_grey"/></visual>
    <visual><origin xyz="0 0 0.035"/><geometry><cylinder radius="0.016" length="0.010"/></geometry><material name="cup_blue"/></visual>
    <collision><origin xyz="0 0 0.035"/><geometry><cylinder radius="0.016" length="0.010"/></geometry></collision>
    <inertial><origin xyz="0 0 0.03"/><mass value="0.05"/>
      <inertia ixx="0.0000060" iyy="0.0000060" izz="0.0000040" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="cup_tip_joint" type="fixed">
    <parent link="rod"/><child link="cup_tip"/><origin xyz="0 0 0.040"/>
  </joint>
  <link name="cup_tip"><inertial><mass value="0.001"/><inertia ixx="1e-8" iyy="1e-8" izz="1e-8" ixy="0" ixz="0" iyz="0"/></inertial></link>

  <!-- Between the finger pads, at the middle of their length: the grasp and push point. -->
  <joint name="finger_mid_joint" type="fixed">
    <parent link="hand_palm"/><child link="finger_mid"/><origin xyz="0 0 0.0675"/>
  </joint>
  <link name="finger_mid"><inertial><mass value="0.001"/><inertia ixx="1e-8" iyy="1e-8" izz="1e-8" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="finger_tip_joint" type="fixed">
    <parent link="hand_palm"/><child link="finger_tip"/><origin xyz="0 0 0.090"/>
  </joint>
  <link name="finger_tip"><inertial><mass value="0.001"/><inertia ixx="1e-8" iyy="1e-8" izz="1e-8" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>
