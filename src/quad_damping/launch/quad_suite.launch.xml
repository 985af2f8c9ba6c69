<?xml version="1.0"?>
<!--
  The quad damping suite for a full ROS 2 install (ros2 launch quad_damping quad_suite.launch.xml).
  One suspension per launch, in its own namespace; several launches share one graph.
  Without ros2launch (as in the PyPI-only environment) use `quad-bringup`, which starts
  the same nodes with the same parameter file and runs a scenario.

  Arguments:
    namespace   suspension namespace, any spelling: quad, /quad, h1/etmx, /h1/etmx (default quad)
    params      parameter file (default: the installed suite_params.yaml of quad_msgs_tools,
                the package that installs the configuration)
    mode        lockstep | realtime; use_sim_time follows it (true only in lockstep, the
                mode that publishes /clock) and is not an argument
    suspension  the plant: a suspension YAML path or a name in config/ (default the aLIGO
                quad); the simulator and the damping node get the same one, the supervisor
                its control.supervisor thresholds (for each setting the params file leaves
                at the shipped value: docs/suspensions.md)
    designs     its design bundle directory ('' = the suspension's own); the damping node
                refuses (fails its configure) a bundle made for another suspension
    law         initial control law
    duration_s  simulated seconds (0 = until stopped); an integer such as 10 is accepted
    bag_path    bag directory of the recorder

  Typing of <param value>: ros2 launch reads a value that holds a substitution as YAML
  after substituting, so 10 would become an integer (the simulator declares duration_s a
  double and refuses it) and law:=off the boolean false. Hence float(...) for the number
  and repr(...) for the strings, which YAML then reads back as what they are.
  test/test_launch_file.py checks every value against the nodes' declared types.
-->
<launch>
  <arg name="namespace" default="quad"/>
  <arg name="params" default="$(find-pkg-share quad_msgs_tools)/config/suite_params.yaml"/>
  <arg name="mode" default="lockstep"/>
  <arg name="suspension" default="quad_aligo.yaml"/>
  <arg name="designs" default=""/>
  <arg name="law" default="simple"/>
  <arg name="duration_s" default="0.0"/>
  <arg name="bag_path" default="quad_bag"/>

  <!-- derived: one leading '/' and no trailing one, whatever the spelling of namespace -->
  <let name="ns" value="$(eval '\'/\' + \'$(var namespace)\'.strip(\'/\')')"/>
  <let name="use_sim_time" value="$(eval '\'$(var mode)\' == \'lockstep\'')"/>

  <group>
    <push-ros-namespace namespace="$(var ns)"/>

    <node pkg="quad_plant_sim" exec="quad-sim" name="sim" output="screen">
      <param from="$(var params)"/>
      <param name="mode" value="$(eval 'repr(\'$(var mode)\')')"/>
      <param name="suspension" value="$(eval 'repr(\'$(var suspension)\')')"/>
      <param name="duration_s" value="$(eval 'float($(var duration_s))')"/>
      <param name="wait_for_subscribers" value="3"/>
    </node>

    <node pkg="quad_damping" exec="quad-damping" name="damping" output="screen">
      <param from="$(var params)"/>
      <param name="control_law" value="$(eval 'repr(\'$(var law)\')')"/>
      <param name="suspension" value="$(eval 'repr(\'$(var suspension)\')')"/>
      <param name="designs" value="$(eval 'repr(\'$(var designs)\')')"/>
      <param name="damping_enabled" value="false"/>
      <param name="use_sim_time" value="$(var use_sim_time)"/>
    </node>

    <node pkg="quad_damping" exec="quad-supervisor" name="supervisor" output="screen">
      <param from="$(var params)"/>
      <!-- its thresholds: the suspension's where the params file leaves the shipped ones -->
      <param name="suspension" value="$(eval 'repr(\'$(var suspension)\')')"/>
      <param name="use_sim_time" value="$(var use_sim_time)"/>
    </node>

    <node pkg="quad_msgs_tools" exec="quad-record" name="recorder" output="screen">
      <param from="$(var params)"/>
      <param name="bag_path" value="$(eval 'repr(\'$(var bag_path)\')')"/>
      <param name="namespace" value="$(var ns)"/>
      <param name="use_sim_time" value="$(var use_sim_time)"/>
    </node>
  </group>
</launch>
