<?xml version="1.0"?>
<!-- A UR5-class arm: the UR5's joint layout with round numbers of our own (the ship_arm example's). -->
<robot name="ur5_class">
  <link name="base_link"><inertial><mass value="4.0"/><origin xyz="0 0 0"/>
    <inertia ixx="0.0044" ixy="0" ixz="0" iyy="0.0044" iyz="0" izz="0.0072"/></inertial></link>
  <link name="shoulder"><inertial><mass value="3.7"/><origin xyz="0 0 0"/>
    <inertia ixx="0.010" ixy="0" ixz="0" iyy="0.010" iyz="0" izz="0.0067"/></inertial></link>
  <link name="upper_arm"><inertial><mass value="8.4"/><origin xyz="0 0 0.21"/>
    <inertia ixx="0.13" ixy="0" ixz="0" iyy="0.13" iyz="0" izz="0.015"/></inertial></link>
  <link name="forearm"><inertial><mass value="2.3"/><origin xyz="0 0 0.20"/>
    <inertia ixx="0.031" ixy="0" ixz="0" iyy="0.031" iyz="0" izz="0.004"/></inertial></link>
  <link name="wrist_1"><inertial><mass value="1.2"/><origin xyz="0 0 0"/>
    <inertia ixx="0.0022" ixy="0" ixz="0" iyy="0.0022" iyz="0" izz="0.0022"/></inertial></link>
  <link name="wrist_2"><inertial><mass value="1.2"/><origin xyz="0 0 0"/>
    <inertia ixx="0.0022" ixy="0" ixz="0" iyy="0.0022" iyz="0" izz="0.0022"/></inertial></link>
  <link name="wrist_3"><inertial><mass value="0.2"/><origin xyz="0 0 0"/>
    <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0002"/></inertial></link>
  <link name="tool"/>
  <joint name="shoulder_pan" type="revolute"><parent link="base_link"/><child link="shoulder"/>
    <origin xyz="0 0 0.09"/><axis xyz="0 0 1"/><limit lower="-6.3" upper="6.3" effort="150" velocity="3"/></joint>
  <joint name="shoulder_lift" type="revolute"><parent link="shoulder"/><child link="upper_arm"/>
    <origin xyz="0 0.14 0"/><axis xyz="0 1 0"/><limit lower="-6.3" upper="6.3" effort="150" velocity="3"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0 -0.12 0.42"/><axis xyz="0 1 0"/><limit lower="-3.2" upper="3.2" effort="150" velocity="3"/></joint>
  <joint name="wrist_1" type="revolute"><parent link="forearm"/><child link="wrist_1"/>
    <origin xyz="0 0 0.39"/><axis xyz="0 1 0"/><limit lower="-6.3" upper="6.3" effort="28" velocity="3"/></joint>
  <joint name="wrist_2" type="revolute"><parent link="wrist_1"/><child link="wrist_2"/>
    <origin xyz="0 0.09 0"/><axis xyz="0 0 1"/><limit lower="-6.3" upper="6.3" effort="28" velocity="3"/></joint>
  <joint name="wrist_3" type="revolute"><parent link="wrist_2"/><child link="wrist_3"/>
    <origin xyz="0 0 0.09"/><axis xyz="0 1 0"/><limit lower="-6.3" upper="6.3" effort="28" velocity="3"/></joint>
  <joint name="flange" type="fixed"><parent link="wrist_3"/><child link="tool"/>
    <origin xyz="0 0.08 0"/></joint>
</robot>
