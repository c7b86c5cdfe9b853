<?xml version="1.0"?>
<package format="2">
  <name>tactile_drake</name>
  <version>0.1.0</version>
  <description>Models of the tactile-drake arms and objects.</description>
  <maintainer email="maintainers@tactile-drake.invalid">tactile-drake</maintainer>
  <license>BSD-3-Clause</license>
</package>
