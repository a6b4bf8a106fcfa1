<?xml version="1.0"?>
<!--
  baxter2048: Baxter's torso and right arm, holding a stylus.

  Written for this project from Rethink Robotics' published Baxter figures (baxter_description):
  joint origins, axes, limits (position, effort, velocity), damping and link inertials are Rethink's
  numbers; frame and joint names are Rethink's so that tools written against their URDF work here.
  What is ours: collision/visual geometry as primitives (cylinders, boxes, spheres, sized to the real
  links: Rethink's own collision cylinders where they publish one), no meshes, no head, no left arm,
  and a stylus fixed to right_gripper with a frame stylus_tip at its rounded tip.

  Frames (all z-up, metres, radians). The base frame `base` is Baxter's: on the torso axis at the top
  of the pedestal, x forward, y to the robot's left, about 0.93 m above the floor.
  Chain: base -torso_t0-> torso -right_torso_arm_mount-> right_arm_mount -right_s0-> right_upper_shoulder
    -right_s1-> right_lower_shoulder -right_e0-> right_upper_elbow -right_e1-> right_lower_elbow
    -right_w0-> right_upper_forearm -right_w1-> right_lower_forearm -right_w2-> right_wrist
    -right_hand-> right_hand -right_gripper_base-> right_gripper_base -right_endpoint-> right_gripper
    -stylus_joint-> stylus -stylus_tip_joint-> stylus_tip
  and right_hand -right_hand_camera-> right_hand_camera (the camera looks along its +z),
  torso -pedestal_fixed-> pedestal.
  Every revolute joint turns about its frame's +z axis.
-->
<robot name="baxter_right_arm">

  <material name="baxter_red"><color rgba="0.55 0.08 0.08 1"/></material>
  <material name="dark_grey"><color rgba="0.20 0.20 0.20 1"/></material>
  <material name="black"><color rgba="0.05 0.05 0.05 1"/></material>
  <material name="steel"><color rgba="0.62 0.63 0.65 1"/></material>
  <material name="rubber"><color rgba="0.10 0.10 0.12 1"/></material>

  <!-- ================================================================ base, torso, pedestal -->
  <link name="base"/>

  <link name="torso">
    <!-- Chest: from the waist to above the shoulders (the head, removed here, sits at z = 0.686). -->
    <visual>
      <origin xyz="-0.05 0 0.18" rpy="0 0 0"/>
      <geometry><box size="0.30 0.28 0.52"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision>
      <origin xyz="-0.05 0 0.18" rpy="0 0 0"/>
      <geometry><box size="0.30 0.28 0.52"/></geometry>
    </collision>
    <!-- Waist, where the torso sits on the pedestal. -->
    <visual>
      <origin xyz="-0.03 0 -0.12" rpy="0 0 0"/>
      <geometry><cylinder radius="0.14" length="0.12"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision>
      <origin xyz="-0.03 0 -0.12" rpy="0 0 0"/>
      <geometry><cylinder radius="0.14" length="0.12"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="35.336455"/>
      <inertia ixx="1.849155" ixy="-0.000354" ixz="-0.154188" iyy="1.662671" iyz="0.003292" izz="0.802239"/>
    </inertial>
  </link>

  <joint name="torso_t0" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="torso"/>
  </joint>

  <link name="pedestal">
    <!-- Column from the waist down to the foot; the floor is at z = -0.93 in the base frame. -->
    <visual>
      <origin xyz="-0.03 0 -0.53" rpy="0 0 0"/>
      <geometry><cylinder radius="0.10" length="0.70"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="-0.03 0 -0.53" rpy="0 0 0"/>
      <geometry><cylinder radius="0.10" length="0.70"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.03 0 -0.905" rpy="0 0 0"/>
      <geometry><box size="0.60 0.56 0.05"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="-0.03 0 -0.905" rpy="0 0 0"/>
      <geometry><box size="0.60 0.56 0.05"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="60.86397744"/>
      <inertia ixx="5.0635929" ixy="0.00103417" ixz="0.80199628" iyy="6.08689388" iyz="0.00105311" izz="4.96191932"/>
    </inertial>
  </link>

  <joint name="pedestal_fixed" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="pedestal"/>
  </joint>

  <!-- ================================================================ right arm -->
  <!-- The arm mount: the shoulder flange, yawed 45 degrees outwards. -->
  <link name="right_arm_mount"/>

  <joint name="right_torso_arm_mount" type="fixed">
    <origin xyz="0.024645 -0.219645 0.118588" rpy="0 0 -0.7854"/>
    <parent link="torso"/>
    <child link="right_arm_mount"/>
  </joint>

  <!-- S0: shoulder yaw housing, a vertical column up to the S1 axis. -->
  <link name="right_upper_shoulder">
    <visual>
      <origin xyz="0 0 0.1361" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2722"/></geometry>
      <material name="baxter_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.1361" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2722"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.01783 0.00086 0.19127" rpy="0 0 0"/>
      <mass value="5.70044"/>
      <inertia ixx="0.04709102262" ixy="0.00012787556" ixz="0.00614870039" iyy="0.03766976455" iyz="0.00078086899" izz="0.03595988478"/>
    </inertial>
  </link>

  <joint name="right_s0" type="revolute">
    <origin xyz="0.055695 0 0.011038" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <parent link="right_arm_mount"/>
    <child link="right_upper_shoulder"/>
    <limit lower="-1.70167993878" upper="1.70167993878" effort="50.0" velocity="1.5"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>

  <!-- S1: shoulder pitch housing, a drum about the S1 axis (its frame's z). -->
  <link name="right_lower_shoulder">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.06845 0.00269 -0.00529" rpy="0 0 0"/>
      <mass value="3.22698"/>
      <inertia ixx="0.01175209419" ixy="-0.00030096398" ixz="0.00207675762" iyy="0.0278859752" iyz="-0.00018821993" izz="0.02078749298"/>
    </inertial>
  </link>

  <joint name="right_s1" type="revolute">
    <origin xyz="0.069 0 0.27035" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <parent link="right_upper_shoulder"/>
    <child link="right_lower_shoulder"/>
    <limit lower="-2.147" upper="1.047" effort="100.0" velocity="1.5"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>

  <!-- E0: the upper arm, along its frame's z from the S1 drum (z = -0.102) to the E1 axis. -->
  <link name="right_upper_elbow">
    <visual>
      <origin xyz="0 0 0.083" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.38"/></geometry>
      <material name="baxter_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.083" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.38"/></geometry>
    </collision>
    <inertial>
      <origin xyz="-0.00276 0.00132 0.18086" rpy="0 0 0"/>
      <mass value="4.31272"/>
      <inertia ixx="0.02661733557" ixy="0.00029270634" ixz="0.00392189887" iyy="0.02844355207" iyz="0.0010838933" izz="0.01248008322"/>
    </inertial>
  </link>

  <joint name="right_e0" type="revolute">
    <origin xyz="0.102 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <axis xyz="0 0 1"/>
    <parent link="right_lower_shoulder"/>
    <child link="right_upper_elbow"/>
    <limit lower="-3.05417993878" upper="3.05417993878" effort="50.0" velocity="1.5"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>

  <!-- E1: elbow pitch housing, a drum about the E1 axis. -->
  <link name="right_lower_elbow">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.10"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.10"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.02611 0.00159 -0.01117" rpy="0 0 0"/>
      <mass value="2.07206"/>
      <inertia ixx="0.00711582686" ixy="0.00036036173" ixz="0.0007459496" iyy="0.01318227876" iyz="-0.00019663418" izz="0.00926852064"/>
    </inertial>
  </link>

  <joint name="right_e1" type="revolute">
    <origin xyz="0.069 0 0.26242" rpy="-1.57079632679 -1.57079632679 0"/>
    <axis xyz="0 0 1"/>
    <parent link="right_upper_elbow"/>
    <child link="right_lower_elbow"/>
    <limit lower="-0.05" upper="2.618" effort="50.0" velocity="1.5"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>

  <!-- W0: the forearm, along its frame's z from the E1 drum (z = -0.104) to the W1 axis. -->
  <link name="right_upper_forearm">
    <visual>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.35"/></geometry>
      <material name="baxter_red"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.35"/></geometry>
    </collision>
    <inertial>
      <origin xyz="-0.00168 0.0046 0.13952" rpy="0 0 0"/>
      <mass value="2.24665"/>
      <inertia ixx="0.01667742825" ixy="0.00018403705" ixz="0.00018657629" iyy="0.01675457264" iyz="-0.00064732352" izz="0.0037463115"/>
    </inertial>
  </link>

  <joint name="right_w0" type="revolute">
    <origin xyz="0.10359 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <axis xyz="0 0 1"/>
    <parent link="right_lower_elbow"/>
    <child link="right_upper_forearm"/>
    <limit lower="-3.059" upper="3.059" effort="15.0" velocity="4.0"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>

  <!-- W1: wrist pitch housing, a drum about the W1 axis. -->
  <link name="right_lower_forearm">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.10"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.10"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.06041 0.00697 0.006" rpy="0 0 0"/>
      <mass value="1.60979"/>
      <inertia ixx="0.00387607152" ixy="-0.00044384784" ixz="-0.00021115038" iyy="0.00700537914" iyz="0.00015348067" izz="0.0055275524"/>
    </inertial>
  </link>

  <joint name="right_w1" type="revolute">
    <origin xyz="0.01 0 0.2707" rpy="-1.57079632679 -1.57079632679 0"/>
    <axis xyz="0 0 1"/>
    <parent link="right_upper_forearm"/>
    <child link="right_lower_forearm"/>
    <limit lower="-1.57079632679" upper="2.094" effort="15.0" velocity="4.0"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>

  <!-- W2: wrist roll, the cuff up to the hand flange (z = 0.11355). -->
  <link name="right_wrist">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.14"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.14"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.00198 0.00125 0.01855" rpy="0 0 0"/>
      <mass value="0.35093"/>
      <inertia ixx="0.00025289155" ixy="0.00000575311" ixz="-0.00000159345" iyy="0.0002688601" iyz="-0.00000519818" izz="0.0003074118"/>
    </inertial>
  </link>

  <joint name="right_w2" type="revolute">
    <origin xyz="0.115975 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <axis xyz="0 0 1"/>
    <parent link="right_lower_forearm"/>
    <child link="right_wrist"/>
    <limit lower="-3.059" upper="3.059" effort="15.0" velocity="4.0"/>
    <dynamics damping="0.7" friction="0.0"/>
  </joint>

  <!-- The hand: the flange at the end of the cuff; its +z points out of the arm. -->
  <link name="right_hand">
    <visual>
      <origin xyz="0 0 -0.0232" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.0464"/></geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.0232" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.0464"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.01093 0.00042 -0.01532" rpy="0 0 0"/>
      <mass value="0.19125"/>
      <inertia ixx="0.00017588" ixy="0.00000147073" ixz="0.0000243633" iyy="0.00021166377" iyz="0.00000172689" izz="0.00023745397"/>
    </inertial>
  </link>

  <joint name="right_hand" type="fixed">
    <origin xyz="0 0 0.11355" rpy="0 0 0"/>
    <parent link="right_wrist"/>
    <child link="right_hand"/>
  </joint>

  <!-- The cuff camera. It looks along its frame's +z (out of the hand); image x along frame x.
       The housing lies behind the lens so a simulated camera at this frame sees past it. -->
  <link name="right_hand_camera">
    <visual>
      <origin xyz="0 0 -0.0085" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.015"/></geometry>
      <material name="black"/>
    </visual>
  </link>

  <joint name="right_hand_camera" type="fixed">
    <origin xyz="0.03825 0.012 0.015355" rpy="0 0 -1.57079633"/>
    <parent link="right_hand"/>
    <child link="right_hand_camera"/>
  </joint>

  <!-- Gripper base: the block bolted to the flange; right_gripper is Rethink's endpoint frame on it. -->
  <link name="right_gripper_base">
    <visual>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <geometry><box size="0.03 0.08 0.025"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <geometry><box size="0.03 0.08 0.025"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.0125" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="2.93e-05" ixy="0" ixz="0" iyy="6.35e-06" iyz="0" izz="3.04e-05"/>
    </inertial>
  </link>

  <joint name="right_gripper_base" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="right_hand"/>
    <child link="right_gripper_base"/>
  </joint>

  <link name="right_gripper"/>

  <joint name="right_endpoint" type="fixed">
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <parent link="right_gripper_base"/>
    <child link="right_gripper"/>
  </joint>

  <!-- ================================================================ stylus -->
  <!-- A capacitive stylus held in the gripper, pointing along right_gripper's +z: a clamp (z 0..0.02),
       a steel rod (radius 4 mm, z 0..0.075) and a rubber ball tip (radius 5 mm, centre z = 0.075).
       Its apex, 8 cm from right_gripper, is the frame stylus_tip (z along the stylus, outwards). -->
  <link name="stylus">
    <visual>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="0.02"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.0375" rpy="0 0 0"/>
      <geometry><cylinder radius="0.004" length="0.075"/></geometry>
      <material name="steel"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0375" rpy="0 0 0"/>
      <geometry><cylinder radius="0.004" length="0.075"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><sphere radius="0.005"/></geometry>
    </collision>
    <inertial>
      <!-- 20 g: aluminium rod, clamp and rubber tip together. -->
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="1.0e-05" ixy="0" ixz="0" iyy="1.0e-05" iyz="0" izz="3.0e-07"/>
    </inertial>
  </link>

  <joint name="stylus_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="right_gripper"/>
    <child link="stylus"/>
  </joint>

  <link name="stylus_tip"/>

  <joint name="stylus_tip_joint" type="fixed">
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <parent link="stylus"/>
    <child link="stylus_tip"/>
  </joint>

</robot>
