<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>pf_msgs_py</name>
  <version>0.1.0</version>
  <description>Message schemas of the Programming-by-Feedback suite: Python dataclasses with a versioned, validated JSON codec over std_msgs/msg/String.</description>
  <maintainer email="maintainers@pf-ros.org">PF ROS maintainers</maintainer>
  <license>Apache-2.0</license>

  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
