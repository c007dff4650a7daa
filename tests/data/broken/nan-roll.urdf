<?xml version="1.0"?>
<!-- A joint whose roll is `nan`: it parses as a number, and must not pass as a mounting. Used by camera-urdf-nan.ron. -->
<robot name="test_robot">
  <link name="base_link"/>
  <link name="camera_link"/>
  <joint name="camera_joint" type="fixed">
    <parent link="base_link"/>
    <child link="camera_link"/>
    <origin xyz="0.10 0.0 0.86" rpy="nan 0.03 0"/>
  </joint>
</robot>
