<?xml version="1.0"?>
<!--
  The quad damping suite for a full ROS 2 install (ros2 launch quad_damping quad_suite.launch.xml).
  One suspension per launch, in its own namespace; several launches share one graph.
  Without ros2launch (as in the PyPI-only environment) use `quad-bringup`, which starts
  the same nodes with the same parameter file and runs a scenario.

  Arguments:
    namespace   suspension namespace, e.g. h1/etmx (default quad)
    params      parameter file (default: the installed config/suite_params.yaml)
    mode        lockstep | realtime
    law         initial control law
    duration_s  simulated seconds (0 = until stopped)
    bag_path    bag directory of the recorder
-->
<launch>
  <arg name="namespace" default="quad"/>
  <arg name="params" default="$(find-pkg-share quad_damping)/config/suite_params.yaml"/>
  <arg name="mode" default="lockstep"/>
  <arg name="law" default="simple"/>
  <arg name="duration_s" default="0.0"/>
  <arg name="bag_path" default="quad_bag"/>
  <arg name="use_sim_time" default="true"/>

  <group>
    <push-ros-namespace namespace="$(var namespace)"/>

    <node pkg="quad_plant_sim" exec="quad-sim" name="sim" output="screen">
      <param from="$(var params)"/>
      <param name="mode" value="$(var mode)"/>
      <param name="duration_s" value="$(var duration_s)"/>
      <param name="wait_for_subscribers" value="3"/>
    </node>

    <node pkg="quad_damping" exec="quad-damping" name="damping" output="screen">
      <param from="$(var params)"/>
      <param name="control_law" value="$(var law)"/>
      <param name="damping_enabled" value="false"/>
      <param name="use_sim_time" value="$(var use_sim_time)"/>
    </node>

    <node pkg="quad_damping" exec="quad-supervisor" name="supervisor" output="screen">
      <param from="$(var params)"/>
      <param name="use_sim_time" value="$(var use_sim_time)"/>
    </node>

    <node pkg="quad_msgs_tools" exec="quad-record" name="recorder" output="screen">
      <param from="$(var params)"/>
      <param name="bag_path" value="$(var bag_path)"/>
      <param name="namespace" value="/$(var namespace)"/>
      <param name="use_sim_time" value="$(var use_sim_time)"/>
    </node>
  </group>
</launch>
