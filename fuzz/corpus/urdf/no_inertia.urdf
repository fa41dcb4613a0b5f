<?xml version="1.0"?>
<robot name="no_inertia">
  <link name="base_link">
    <collision><geometry><box size="0.5 0.5 0.5"/></geometry></collision>
  </link>
</robot>
