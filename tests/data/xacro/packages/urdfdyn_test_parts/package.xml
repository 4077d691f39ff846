<?xml version="1.0"?>
<package format="3">
  <name>urdfdyn_test_parts</name>
  <version>0.0.0</version>
  <description>Parts included by urdfdyn's xacro test fixture through $(find).</description>
  <maintainer email="none@example.com">urdfdyn</maintainer>
  <license>MIT</license>
</package>
