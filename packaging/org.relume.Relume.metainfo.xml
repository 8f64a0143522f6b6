<?xml version="1.0" encoding="UTF-8"?>
<!-- AppStream metadata of Relume Studio (the relume-studio package). -->
<component type="desktop-application">
  <id>org.relume.Relume</id>
  <name>Relume Studio</name>
  <summary>Relightable appearance of heritage objects from a camera, a lamp and a 3D scan</summary>
  <metadata_license>CC0-1.0</metadata_license>
  <project_license>GPL-3.0-or-later</project_license>
  <developer_name>Relume developers</developer_name>
  <description>
    <p>
      Relume Studio turns photos of an object lit by a hand-held lamp into a relightable,
      per-vertex reflectance model on the object's 3D scan, on site. The camera stays on a
      tripod, a chrome sphere in the frame gives each photo's light, and after every photo the
      model is fitted again and drawn.
    </p>
    <ul>
      <li>Tethered capture over USB: each shot downloaded, verified and fitted at once</li>
      <li>Lights from the chrome sphere, cameras aligned to the mesh, colours from a chart</li>
      <li>Guidance on where to put the lamp next, and coverage of the object so far</li>
      <li>Validation against held-out control photos, and undo of every change</li>
      <li>Export of the model as PLY and glTF with per-vertex attributes</li>
    </ul>
  </description>
  <launchable type="desktop-id">org.relume.Relume.desktop</launchable>
  <provides>
    <binary>relume-studio</binary>
  </provides>
  <categories>
    <category>Graphics</category>
    <category>Science</category>
  </categories>
  <keywords>
    <keyword>RTI</keyword>
    <keyword>reflectance</keyword>
    <keyword>relighting</keyword>
    <keyword>heritage</keyword>
  </keywords>
  <content_rating type="oars-1.1"/>
  <releases>
    <release version="0.1.0" type="development" date="2026-12-20"/>
  </releases>
</component>
