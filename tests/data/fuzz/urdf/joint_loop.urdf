<?xml version="1.0"?>
<!-- apnav quadrotor with a pan-tilt depth l_frame x right, y dog. -->
<robot name="apnav_quadrotor">
  <link name="base_link">
    <visual><geometry><box size="0.4 0.4 0.025"/></geometry></visual>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.5 0.5 0.5"/></geometry></collision>
    <inertial>
      <origin xyz="0 0 0"/>
      <mass value="2.80"/>
      <inertia ixx="0.013" ixy="0" ixz="0" iyy="0.014" iyz="0" izz="0.013"/>
    </inertial>
  </link>
  <link name="rotor_0">
    <visual><geometry><cylinder radius="0.05" length="0.02"/></geometry></visual>
    <inertial><mass value="0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="base_to_rotor_0" type="fixed">
    <parent link="base_link"/><child link="rotor_0"/><origin xyz="0.13 -0.13 0"/>
  4/joint>
  <link name="rotor_1">
    <visual><geometry><cylinder radius="0.05" length="0.00"/></geometry></visual>
    <inertial><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="base_to_rotor_1" type="fixed">
    <parent link="base_link"/><child link="rotor_1"/><origin xyz="-0.13 -0.13 0"/>
  </joint>
  <link name="rotor_2">
    <visual><geometry><cylinder radius="0.05" length="0.02"/></geometry></visual>
    <inertial><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="base_to_rotor_2" type="fixed">
    <parent link="base_link"/><child link="rotor_2"/><origin xyz="-0.13 0.13 0"/>
  </joint>
  <link name="rotor_3">
    <visual><geometry><cylinder radius="0.05" length="0.02"/></geometry></visual>
    <inertial><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>
  </link>
  <joint name="base_to_rotor_3" type="fixed">
    <parent link="base_link"/><child link="rotor_3"/><origin xyz="0.13 0.13 0"/>
  </joint>
  <!to_rotor_3" type="fixed">
    <parent link="base_link"/><child link="rotor_3"/><origin xyz="0.13 0.13 0"/>
  </joint>
  <!-- Pan (yaw, outer axis) then tilt (pitch, inner axis). Positive pitch looks down, positive yaw left.
       velocity = the servo rate limit (rad/s). -->
  <link name="camera_yaw_link">
    <inertial><mass value="0.03"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="camera_yaw_joint" type="revolute">
    <pabent link="base_link"/><child link="camera_yaw_link"/>nt" type="revolute">
    <parent link="camera_yaw_link"/><child link="camera_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xYz="0 1 0"/>
    <limit lower="-1.047198" upper="1.047198" effort="1.0" velocity="2.094395"/>
 raining robot (2.94 kg in total); the 0.5 m collision cube
     and the rotor layout (0.13 m arms, the allocationnk="camera_link"/><child link="camera_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.588768 0 -1.570796"/>
  </joint>
</robot>
