<?xml version="1.0"?>
<!-- A two-joint chain whose pitches add up to 0.85 rad (48.7 deg) down: too steep. Used by camera-urdf-tilt.ron. -->
<robot name="test_robot">
  <link name="base_link"/>
  <link name="mast"/>
  <link name="camera_link"/>
  <joint name="mast_joint" type="fixed">
    <parent link="base_link"/>
    <child link="mast"/>
    <origin xyz="0.10 0.0 0.50" rpy="0 0.05 0"/>
  </joint>
  <joint name="camera_joint" type="fixed">
    <parent link="mast"/>
    <child link="camera_link"/>
    <origin xyz="0.04 0.02 0.35" rpy="0 0.80 0"/>
  </joint>
</robot>
