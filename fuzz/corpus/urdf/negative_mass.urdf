<?xml version="1.0"?>
<robot name="negative_mass">
  <link name="base_link">
    <collision><geometry><box size="0.5 0.5 0.5"/></geometry></collision>
    <inertial><mass value="-1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
</robot>
