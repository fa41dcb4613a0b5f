<?xml version="1.0"?>
<robot name="missing_link">
  <link name="base_link">
    <collision><geometry><box size="0.5 0.5 0.5"/></geometry></collision>
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="camera_yaw_joint" type="revolute">
    <parent link="base_link"/><child link="camera_yaw_link"/>
    <axis xyz="0 0 1"/><limit lower="-0.7" upper="0.7" effort="1" velocity="2"/>
  </joint>
</robot>
