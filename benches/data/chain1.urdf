<?xml version="1.0"?>
<robot name="chain1">
<link name="base"/>
<link name="l0"><inertial><origin xyz="0.01 0.02 0.1" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.02" ixy="0.001" ixz="0.0005" iyy="0.018" iyz="0.0002" izz="0.01"/></inertial></link>
<joint name="j0" type="revolute"><parent link="base"/><child link="l0"/><origin xyz="0.0 0.05 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="5"/></joint>
</robot>
