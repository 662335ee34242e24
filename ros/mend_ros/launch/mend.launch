<launch>
  <!-- mend on a robot:
       roslaunch mend_ros mend.launch scenario:=/path/S.toml mapping:=/path/M.yaml
       With fake:=true a fake robot simulates the scenario (its objects,
       base, arm and the scenario's disturbances) behind the same interfaces. -->
  <arg name="scenario"/>
  <arg name="mapping"/>
  <arg name="log" default=""/>
  <arg name="report" default=""/>
  <arg name="until_time" default=""/>
  <arg name="cycles" default=""/>
  <arg name="fake" default="false"/>

  <node if="$(arg fake)" pkg="mend_ros" type="fake_robot.py" name="fake_robot" output="screen">
    <param name="scenario" value="$(arg scenario)"/>
  </node>

  <!-- required: when the run ends (or the node refuses to start), the
       launch ends with it. -->
  <node pkg="mend_ros" type="mend_node.py" name="mend" output="screen" required="true">
    <param name="scenario" value="$(arg scenario)"/>
    <param name="mapping" value="$(arg mapping)"/>
    <param name="log" value="$(arg log)"/>
    <param name="report" value="$(arg report)"/>
    <param name="until_time" value="$(arg until_time)"/>
    <param name="cycles" value="$(arg cycles)"/>
  </node>
</launch>
