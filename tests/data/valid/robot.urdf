<?xml version="1.0"?>
<!-- A two-joint chain base_link -> mast -> camera_link for tests/camera URDF mounting.
     Both joints pitch down (positive pitch about y looks down in REP 103). -->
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
    <origin xyz="0.04 0.02 0.35" rpy="0 0.02 0"/>
  </joint>
</robot>
