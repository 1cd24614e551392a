<?xml version="1.0"?>
<!-- Makes package://fg_drake/... resolve to this folder for Drake's Parser (see fg_drake/station/parsing.py). -->
<package format="2">
  <name>fg_drake</name>
  <version>0.1.0</version>
  <description>Robot and environment models of fg_drake: Kinova Gen3 7-DoF, Robotiq 2F-85, table.</description>
  <maintainer email="fg_drake@example.invalid">fg_drake</maintainer>
  <license>BSD-3-Clause</license>
</package>
