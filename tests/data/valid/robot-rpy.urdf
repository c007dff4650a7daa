<?xml version="1.0"?>
<!-- Camera links mounted with roll and yaw as well as pitch, for the full URDF
     orientation tests: camera_link hangs off base_link by one joint;
     mast_camera by two, each turning about more than one axis. -->
<robot name="rpy_robot">
  <link name="base_link"/>
  <link name="camera_link"/>
  <link name="mast"/>
  <link name="mast_camera"/>
  <joint name="camera_joint" type="fixed">
    <parent link="base_link"/>
    <child link="camera_link"/>
    <origin xyz="0.10 0.05 0.80" rpy="0.02 0.05 -0.04"/>
  </joint>
  <joint name="mast_joint" type="fixed">
    <parent link="base_link"/>
    <child link="mast"/>
    <origin xyz="0.0 0.0 0.50" rpy="0 0 0.10"/>
  </joint>
  <joint name="mast_camera_joint" type="fixed">
    <parent link="mast"/>
    <child link="mast_camera"/>
    <origin xyz="0.05 0.0 0.30" rpy="0.03 0.04 0"/>
  </joint>
</robot>
