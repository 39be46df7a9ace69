<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>pf_ros</name>
  <version>0.1.0</version>
  <description>Programming by Feedback (Akrour et al., ICML 2014): the learner node (posterior over the user's utility, noise model, query selection, policy optimisation) and the feedback node.</description>
  <maintainer email="maintainers@pf-ros.org">PF ROS maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>pf_msgs_py</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rosidl_runtime_py</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- cyclonedds (the dds backend, used only without ROS) has no rosdep key: pip extra [dds]. -->
  <!-- cma (pycma, pf_ros.cmaes) has no rosdep key: README tells ROS users to pip install it. -->

  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
