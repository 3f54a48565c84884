<?xml version="1.0"?>
<!-- minipod: a small 3-DOF-per-leg quadruped written by hand for legforce tests and examples.
     All numbers are chosen by legforce (plausible for a 3 kg robot); none comes from the seeds.
     Leg: hip abduction about x, hip pitch about y, knee about y; thigh and shank 0.12 m. -->
<robot name="minipod">
  <link name="base">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0.00487" ixy="0" ixz="0" iyy="0.0156" iyz="0" izz="0.0193"/></inertial>
  </link>
  <link name="FL_hip_link">
    <inertial><origin xyz="0 0.015 0" rpy="0 0 0"/><mass value="0.08"/>
      <inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="2e-5"/></inertial>
  </link>
  <joint name="FL_abduction" type="revolute">
    <parent link="base"/><child link="FL_hip_link"/>
    <origin xyz="0.12 0.06 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="6" velocity="10"/>
  </joint>
  <link name="FL_thigh">
    <inertial><origin xyz="0 0 -0.06" rpy="0 0 0"/><mass value="0.12"/>
      <inertia ixx="1.5e-4" ixy="0" ixz="0" iyy="1.5e-4" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="FL_hip" type="revolute">
    <parent link="FL_hip_link"/><child link="FL_thigh"/>
    <origin xyz="0 0.03 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="6" velocity="10"/>
  </joint>
  <link name="FL_shank">
    <inertial><origin xyz="0 0 -0.06" rpy="0 0 0"/><mass value="0.06"/>
      <inertia ixx="7.5e-5" ixy="0" ixz="0" iyy="7.5e-5" iyz="0" izz="5e-6"/></inertial>
  </link>
  <joint name="FL_knee" type="revolute">
    <parent link="FL_thigh"/><child link="FL_shank"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="-0.1" effort="6" velocity="10"/>
  </joint>
  <link name="FL_foot"/>
  <joint name="FL_foot_fixed" type="fixed">
    <parent link="FL_shank"/><child link="FL_foot"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
  </joint>
  <link name="FR_hip_link">
    <inertial><origin xyz="0 -0.015 0" rpy="0 0 0"/><mass value="0.08"/>
      <inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="2e-5"/></inertial>
  </link>
  <joint name="FR_abduction" type="revolute">
    <parent link="base"/><child link="FR_hip_link"/>
    <origin xyz="0.12 -0.06 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="6" velocity="10"/>
  </joint>
  <link name="FR_thigh">
    <inertial><origin xyz="0 0 -0.06" rpy="0 0 0"/><mass value="0.12"/>
      <inertia ixx="1.5e-4" ixy="0" ixz="0" iyy="1.5e-4" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="FR_hip" type="revolute">
    <parent link="FR_hip_link"/><child link="FR_thigh"/>
    <origin xyz="0 -0.03 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="6" velocity="10"/>
  </joint>
  <link name="FR_shank">
    <inertial><origin xyz="0 0 -0.06" rpy="0 0 0"/><mass value="0.06"/>
      <inertia ixx="7.5e-5" ixy="0" ixz="0" iyy="7.5e-5" iyz="0" izz="5e-6"/></inertial>
  </link>
  <joint name="FR_knee" type="revolute">
    <parent link="FR_thigh"/><child link="FR_shank"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="-0.1" effort="6" velocity="10"/>
  </joint>
  <link name="FR_foot"/>
  <joint name="FR_foot_fixed" type="fixed">
    <parent link="FR_shank"/><child link="FR_foot"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
  </joint>
  <link name="HL_hip_link">
    <inertial><origin xyz="0 0.015 0" rpy="0 0 0"/><mass value="0.08"/>
      <inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="2e-5"/></inertial>
  </link>
  <joint name="HL_abduction" type="revolute">
    <parent link="base"/><child link="HL_hip_link"/>
    <origin xyz="-0.12 0.06 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="6" velocity="10"/>
  </joint>
  <link name="HL_thigh">
    <inertial><origin xyz="0 0 -0.06" rpy="0 0 0"/><mass value="0.12"/>
      <inertia ixx="1.5e-4" ixy="0" ixz="0" iyy="1.5e-4" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="HL_hip" type="revolute">
    <parent link="HL_hip_link"/><child link="HL_thigh"/>
    <origin xyz="0 0.03 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="6" velocity="10"/>
  </joint>
  <link name="HL_shank">
    <inertial><origin xyz="0 0 -0.06" rpy="0 0 0"/><mass value="0.06"/>
      <inertia ixx="7.5e-5" ixy="0" ixz="0" iyy="7.5e-5" iyz="0" izz="5e-6"/></inertial>
  </link>
  <joint name="HL_knee" type="revolute">
    <parent link="HL_thigh"/><child link="HL_shank"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="-0.1" effort="6" velocity="10"/>
  </joint>
  <link name="HL_foot"/>
  <joint name="HL_foot_fixed" type="fixed">
    <parent link="HL_shank"/><child link="HL_foot"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
  </joint>
  <link name="HR_hip_link">
    <inertial><origin xyz="0 -0.015 0" rpy="0 0 0"/><mass value="0.08"/>
      <inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="2e-5"/></inertial>
  </link>
  <joint name="HR_abduction" type="revolute">
    <parent link="base"/><child link="HR_hip_link"/>
    <origin xyz="-0.12 -0.06 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="6" velocity="10"/>
  </joint>
  <link name="HR_thigh">
    <inertial><origin xyz="0 0 -0.06" rpy="0 0 0"/><mass value="0.12"/>
      <inertia ixx="1.5e-4" ixy="0" ixz="0" iyy="1.5e-4" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="HR_hip" type="revolute">
    <parent link="HR_hip_link"/><child link="HR_thigh"/>
    <origin xyz="0 -0.03 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.6" upper="1.6" effort="6" velocity="10"/>
  </joint>
  <link name="HR_shank">
    <inertial><origin xyz="0 0 -0.06" rpy="0 0 0"/><mass value="0.06"/>
      <inertia ixx="7.5e-5" ixy="0" ixz="0" iyy="7.5e-5" iyz="0" izz="5e-6"/></inertial>
  </link>
  <joint name="HR_knee" type="revolute">
    <parent link="HR_thigh"/><child link="HR_shank"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="-0.1" effort="6" velocity="10"/>
  </joint>
  <link name="HR_foot"/>
  <joint name="HR_foot_fixed" type="fixed">
    <parent link="HR_shank"/><child link="HR_foot"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
  </joint>
</robot>
