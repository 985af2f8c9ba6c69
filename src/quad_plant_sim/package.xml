<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_plant_sim</name>
  <version>0.1.0</version>
  <description>Rigid-body model, noise models and plant simulator node for multi-stage mirror suspensions.</description>
  <maintainer email="suspensions@example.org">quad damping suite maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every dependency is a rosdep key (docs/install.md); test/test_package_deps.py
       checks this list against the imports of quad_plant_sim/ and test/. -->
  <build_depend>python3-setuptools</build_depend>

  <exec_depend>quad_msgs_tools</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- python-control has no key in rosdistro's python.yaml: a key of the pip convention
       (python3-NAME-pip), defined in rosdep/quad_suite.yaml of this repository. -->
  <exec_depend>python3-control-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
