<?xml version="1.0"?>
<!-- Not well-formed: the link element is never closed. Used by camera-urdf-unparseable.ron. -->
<robot name="broken">
  <link name="base_link">
</robot>
