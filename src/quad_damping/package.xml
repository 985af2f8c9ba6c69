<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_damping</name>
  <version>0.1.0</version>
  <description>Damping control laws, design studies, damping node, supervisor and bring-up for multi-stage suspensions.</description>
  <maintainer email="suspensions@example.org">quad damping suite maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every dependency is a rosdep key (docs/install.md); test/test_package_deps.py
       checks this list against the imports of quad_damping/ and test/. -->
  <build_depend>python3-setuptools</build_depend>

  <exec_depend>quad_msgs_tools</exec_depend>
  <exec_depend>quad_plant_sim</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- python-control and threadpoolctl have no key in rosdistro's python.yaml: keys of
       the pip convention (python3-NAME-pip), defined in rosdep/quad_suite.yaml of this
       repository. -->
  <exec_depend>python3-control-pip</exec_depend>
  <exec_depend>python3-threadpoolctl-pip</exec_depend>
  <!-- launch/quad_suite.launch.xml: `ros2 launch` (pulls launch_xml and launch_ros) -->
  <exec_depend>ros2launch</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
