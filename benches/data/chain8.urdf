<?xml version="1.0"?>
<robot name="chain8">
<link name="base"/>
<link name="l0"><inertial><origin xyz="0.01 0.02 0.1" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0.001" ixz="0.0005" iyy="0.018" iyz="0.0002" izz="0.01"/></inertial></link>
<joint name="j0" type="revolute"><parent link="base"/><child link="l0"/><origin xyz="0.0 0.05 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="5"/></joint>
<link name="l1"><inertial><origin xyz="0.01 0.02 0.11" rpy="0 0 0"/><mass value="1.4"/><inertia ixx="0.021" ixy="0.001" ixz="0.0005" iyy="0.019" iyz="0.0002" izz="0.011"/></inertial></link>
<joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/><origin xyz="0.0 0.05 0.2" rpy="0.1 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="5"/></joint>
<link name="l2"><inertial><origin xyz="0.01 0.02 0.12" rpy="0 0 0"/><mass value="1.3"/><inertia ixx="0.022" ixy="0.001" ixz="0.0005" iyy="0.02" iyz="0.0002" izz="0.012"/></inertial></link>
<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.0 0.05 0.2" rpy="0.2 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="5"/></joint>
<link name="l3"><inertial><origin xyz="0.01 0.02 0.13" rpy="0 0 0"/><mass value="1.2"/><inertia ixx="0.023" ixy="0.001" ixz="0.0005" iyy="0.021" iyz="0.0002" izz="0.013"/></inertial></link>
<joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.0 0.05 0.2" rpy="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="100" velocity="5"/></joint>
<link name="l4"><inertial><origin xyz="0.01 0.02 0.14" rpy="0 0 0"/><mass value="1.1"/><inertia ixx="0.024" ixy="0.001" ixz="0.0005" iyy="0.022" iyz="0.0002" izz="0.014"/></inertial></link>
<joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0.0 0.05 0.2" rpy="0.4 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="5"/></joint>
<link name="l5"><inertial><origin xyz="0.01 0.02 0.15" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.025" ixy="0.001" ixz="0.0005" iyy="0.023" iyz="0.0002" izz="0.015"/></inertial></link>
<joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/><origin xyz="0.0 0.05 0.2" rpy="0.5 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="5"/></joint>
<link name="l6"><inertial><origin xyz="0.01 0.02 0.16" rpy="0 0 0"/><mass value="0.9"/><inertia ixx="0.026" ixy="0.001" ixz="0.0005" iyy="0.024" iyz="0.0002" izz="0.016"/></inertial></link>
<joint name="j6" type="revolute"><parent link="l5"/><child link="l6"/><origin xyz="0.0 0.05 0.2" rpy="0.6 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="5"/></joint>
<link name="l7"><inertial><origin xyz="0.01 0.02 0.17" rpy="0 0 0"/><mass value="0.8"/><inertia ixx="0.027" ixy="0.001" ixz="0.0005" iyy="0.025" iyz="0.0002" izz="0.017"/></inertial></link>
<joint name="j7" type="revolute"><parent link="l6"/><child link="l7"/><origin xyz="0.0 0.05 0.2" rpy="0.7 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="5"/></joint>
</robot>
