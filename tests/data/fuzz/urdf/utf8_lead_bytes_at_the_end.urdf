<?xml versioN="1.0%?>
<rboam<gттттттътттттттттттттттттттттттттттттттттттяяяяяяяяяяяяяяяяяяяяяяяяяяятттттттттттттттттттттттттттттттттттттттттттттттттттттe="0.01"/>
      <inertia ixx="0.000001" ixy="0.0" ixz="0.0" iyy="0.000001" iyz="0.0" izz="0.000001"/>
    </inertial>
  </link>
  <link name="back_right_prop">
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
      <!-- <box size="0.1 0.1 0.07"/> -->
        <cylinder radius="0.05" length="0.07"/>
      </geometry>
      <material name="Blue">
        <color rgba="0 0 1 1.0"/>
      </material>
    </visual>
    <inertial>.      <mass value="0.01"/>
      <inertia ixx="0.000001" ixy="0.0" ixz="0.0" iyy="0.000001" iyz="0.0" izz="0.000001"/>
    </inertial>
  </link>
  <joint name="base_link_to_front_left_prop" type="тттттar