<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>org.relume.Relume</id>
  <name>Relume</name>
  <summary>Relightable reflectance of heritage objects from a camera, a lamp and a 3D scan</summary>
  <metadata_license>CC0-1.0</metadata_license>
  <project_license>LicenseRef-proprietary</project_license>
  <description>
    <p>Relume turns photos of an object under a hand-held light into a per-vertex reflectance
    model on the object's 3D mesh: lights from a chrome sphere, cameras aligned to the mesh,
    a fit after every photo, guidance on where to put the lamp next, and validation against
    control photos. Models export as PLY and glTF.</p>
  </description>
  <launchable type="desktop-id">relume.desktop</launchable>
  <provides><binary>relume</binary></provides>
</component>
