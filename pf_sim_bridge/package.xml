<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>pf_sim_bridge</name>
  <version>0.1.0</version>
  <description>The executor node of the Programming-by-Feedback suite: the paper's gridworld and a PyBullet Nao-like humanoid, features of demonstrations, rendering.</description>
  <maintainer email="maintainers@pf-ros.org">PF ROS maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>pf_msgs_py</exec_depend>
  <exec_depend>pf_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <exec_depend>python3-pybullet-pip</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- matplotlib and tqdm serve the benchmark scripts only (pip extra [bench]). -->
  <!-- rclpy, std_msgs, std_srvs come with pf_ros, whose runtime imports them. -->

  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
