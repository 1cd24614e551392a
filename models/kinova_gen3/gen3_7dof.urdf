<?xml version="1.0"?>
<!--
  Kinova Gen3 7-DoF (no gripper) for Drake, built by fg_drake from published numbers
  (../shared/specs/robots.md, table K1: kortex_description gen3_macro.xacro; bracelet inertial from K2).
  Kinematics and inertials are Kinova's; collision and visual geometry are primitives placed along each link
  (see README.md). Actuators carry the actuators' hard torque limits and PD gains for MultibodyPlant's
  built-in PD-controlled actuators (discrete SAP plant, desired-state input port).
-->
<robot name="gen3" xmlns:drake="http://drake.mit.edu">
  <material name="kinova_grey"><color rgba="0.80 0.80 0.82 1"/></material>
  <material name="kinova_black"><color rgba="0.12 0.12 0.13 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="-0.000648 -0.000166 0.084487" rpy="0 0 0"/>
      <mass value="1.697"/>
      <inertia ixx="0.004622" ixy="9e-06" ixz="6e-05" iyy="0.004495" iyz="9e-06" izz="0.002079"/>
    </inertial>
    <visual name="base_link_shell">
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.15"/></geometry>
      <material name="kinova_grey"/>
    </visual>
    <visual name="base_link_foot">
      <origin xyz="0 0 0.006" rpy="0 0 0"/>
      <geometry><cylinder radius="0.052" length="0.012"/></geometry>
      <material name="kinova_black"/>
    </visual>
    <collision name="base_link_collision">
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.15"/></geometry>
      <drake:proximity_properties>
        <drake:compliant_hydroelastic/>
        <drake:hydroelastic_modulus value="5e7"/>
        <drake:mesh_resolution_hint value="0.03"/>
        <drake:mu_dynamic value="0.5"/>
        <drake:mu_static value="0.5"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="-2.3e-05 -0.010364 -0.07336" rpy="0 0 0"/>
      <mass value="1.3773"/>
      <inertia ixx="0.00457" ixy="1e-06" ixz="2e-06" iyy="0.004831" iyz="0.000448" izz="0.001409"/>
    </inertial>
    <visual name="shoulder_link_shell">
      <origin xyz="0 0.0026875 -0.06419" rpy="0.041844 0 0"/>
      <geometry><capsule radius="0.046" length="0.128492"/></geometry>
      <material name="kinova_grey"/>
    </visual>
    <visual name="shoulder_link_actuator_ring">
      <origin xyz="0 0 -0.008" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.014"/></geometry>
      <material name="kinova_black"/>
    </visual>
    <collision name="shoulder_link_collision">
      <origin xyz="0 0.0026875 -0.06419" rpy="0.041844 0 0"/>
      <geometry><capsule radius="0.046" length="0.128492"/></geometry>
      <drake:proximity_properties>
        <drake:compliant_hydroelastic/>
        <drake:hydroelastic_modulus value="5e7"/>
        <drake:mesh_resolution_hint value="0.03"/>
        <drake:mu_dynamic value="0.5"/>
        <drake:mu_static value="0.5"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <link name="half_arm_1_link">
    <inertial>
      <origin xyz="-4.4e-05 -0.09958 -0.013278" rpy="0 0 0"/>
      <mass value="1.1636"/>
      <inertia ixx="0.011088" ixy="5e-06" ixz="0" iyy="0.001072" iyz="-0.000691" izz="0.011255"/>
    </inertial>
    <visual name="half_arm_1_link_shell">
      <origin xyz="0 -0.10519 -0.0031875" rpy="1.601089 0 0"/>
      <geometry><capsule radius="0.046" length="0.210477"/></geometry>
      <material name="kinova_grey"/>
    </visual>
    <visual name="half_arm_1_link_actuator_ring">
      <origin xyz="0 0 -0.008" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.014"/></geometry>
      <material name="kinova_black"/>
    </visual>
    <collision name="half_arm_1_link_collision">
      <origin xyz="0 -0.10519 -0.0031875" rpy="1.601089 0 0"/>
      <geometry><capsule radius="0.046" length="0.210477"/></geometry>
      <drake:proximity_properties>
        <drake:compliant_hydroelastic/>
        <drake:hydroelastic_modulus value="5e7"/>
        <drake:mesh_resolution_hint value="0.03"/>
        <drake:mu_dynamic value="0.5"/>
        <drake:mu_static value="0.5"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <link name="half_arm_2_link">
    <inertial>
      <origin xyz="-4.4e-05 -0.006641 -0.117892" rpy="0 0 0"/>
      <mass value="1.1636"/>
      <inertia ixx="0.010932" ixy="0" ixz="-7e-06" iyy="0.011127" iyz="0.000606" izz="0.001043"/>
    </inertial>
    <visual name="half_arm_2_link_shell">
      <origin xyz="0 0.0031875 -0.10519" rpy="0.030293 0 0"/>
      <geometry><capsule radius="0.046" length="0.210477"/></geometry>
      <material name="kinova_grey"/>
    </visual>
    <visual name="half_arm_2_link_actuator_ring">
      <origin xyz="0 0 -0.008" rpy="0 0 0"/>
      <geometry><cylinder radius="0.048" length="0.014"/></geometry>
      <material name="kinova_black"/>
    </visual>
    <collision name="half_arm_2_link_collision">
      <origin xyz="0 0.0031875 -0.10519" rpy="0.030293 0 0"/>
      <geometry><capsule radius="0.046" length="0.210477"/></geometry>
      <drake:proximity_properties>
        <drake:compliant_hydroelastic/>
        <drake:hydroelastic_modulus value="5e7"/>
        <drake:mesh_resolution_hint value="0.03"/>
        <drake:mu_dynamic value="0.5"/>
        <drake:mu_static value="0.5"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-1.8e-05 -0.075478 -0.015006" rpy="0 0 0"/>
      <mass value="0.9302"/>
      <inertia ixx="0.008147" ixy="-1e-06" ixz="0" iyy="0.000631" iyz="-0.0005" izz="0.008316"/>
    </inertial>
    <visual name="forearm_link_shell">
      <origin xyz="0 -0.104215 -0.0031875" rpy="1.601373 0 0"/>
      <geometry><capsule radius="0.042" length="0.208527"/></geometry>
      <material name="kinova_grey"/>
    </visual>
    <visual name="forearm_link_actuator_ring">
      <origin xyz="0 0 -0.008" rpy="0 0 0"/>
      <geometry><cylinder radius="0.044" length="0.014"/></geometry>
      <material name="kinova_black"/>
    </visual>
    <collision name="forearm_link_collision">
      <origin xyz="0 -0.104215 -0.0031875" rpy="1.601373 0 0"/>
      <geometry><capsule radius="0.042" length="0.208527"/></geometry>
      <drake:proximity_properties>
        <drake:compliant_hydroelastic/>
        <drake:hydroelastic_modulus value="5e7"/>
        <drake:mesh_resolution_hint value="0.03"/>
        <drake:mu_dynamic value="0.5"/>
        <drake:mu_static value="0.5"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <link name="spherical_wrist_1_link">
    <inertial>
      <origin xyz="1e-06 -0.009432 -0.063883" rpy="0 0 0"/>
      <mass value="0.6781"/>
      <inertia ixx="0.001596" ixy="0" ixz="0" iyy="0.001607" iyz="0.000256" izz="0.000399"/>
    </inertial>
    <visual name="spherical_wrist_1_link_shell">
      <origin xyz="0 8.7525e-05 -0.052965" rpy="0.001653 0 0"/>
      <geometry><capsule radius="0.036" length="0.10593"/></geometry>
      <material name="kinova_grey"/>
    </visual>
    <visual name="spherical_wrist_1_link_actuator_ring">
      <origin xyz="0 0 -0.008" rpy="0 0 0"/>
      <geometry><cylinder radius="0.038" length="0.014"/></geometry>
      <material name="kinova_black"/>
    </visual>
    <collision name="spherical_wrist_1_link_collision">
      <origin xyz="0 8.7525e-05 -0.052965" rpy="0.001653 0 0"/>
      <geometry><capsule radius="0.036" length="0.10593"/></geometry>
      <drake:proximity_properties>
        <drake:compliant_hydroelastic/>
        <drake:hydroelastic_modulus value="5e7"/>
        <drake:mesh_resolution_hint value="0.03"/>
        <drake:mu_dynamic value="0.5"/>
        <drake:mu_static value="0.5"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <link name="spherical_wrist_2_link">
    <inertial>
      <origin xyz="1e-06 -0.045483 -0.00965" rpy="0 0 0"/>
      <mass value="0.6781"/>
      <inertia ixx="0.001641" ixy="0" ixz="0" iyy="0.00041" iyz="-0.000278" izz="0.001641"/>
    </inertial>
    <visual name="spherical_wrist_2_link_shell">
      <origin xyz="0 -0.052965 -8.7525e-05" rpy="1.572449 0 0"/>
      <geometry><capsule radius="0.036" length="0.10593"/></geometry>
      <material name="kinova_grey"/>
    </visual>
    <visual name="spherical_wrist_2_link_actuator_ring">
      <origin xyz="0 0 -0.008" rpy="0 0 0"/>
      <geometry><cylinder radius="0.038" length="0.014"/></geometry>
      <material name="kinova_black"/>
    </visual>
    <collision name="spherical_wrist_2_link_collision">
      <origin xyz="0 -0.052965 -8.7525e-05" rpy="1.572449 0 0"/>
      <geometry><capsule radius="0.036" length="0.10593"/></geometry>
      <drake:proximity_properties>
        <drake:compliant_hydroelastic/>
        <drake:hydroelastic_modulus value="5e7"/>
        <drake:mesh_resolution_hint value="0.03"/>
        <drake:mu_dynamic value="0.5"/>
        <drake:mu_static value="0.5"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <link name="bracelet_link">
    <inertial>
      <origin xyz="-0.000281 -0.011402 -0.029798" rpy="0 0 0"/>
      <mass value="0.5006"/>
      <inertia ixx="0.000587" ixy="3e-06" ixz="3e-06" iyy="0.000369" iyz="0.000118" izz="0.000609"/>
    </inertial>
    <visual name="bracelet_link_shell">
      <origin xyz="0 0 -0.0307625" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.061525"/></geometry>
      <material name="kinova_grey"/>
    </visual>
    <visual name="bracelet_link_actuator_ring">
      <origin xyz="0 0 -0.008" rpy="0 0 0"/>
      <geometry><cylinder radius="0.042" length="0.014"/></geometry>
      <material name="kinova_black"/>
    </visual>
    <visual name="bracelet_link_interface">
      <origin xyz="0 0 -0.0565" rpy="0 0 0"/>
      <geometry><cylinder radius="0.0375" length="0.01"/></geometry>
      <material name="kinova_black"/>
    </visual>
    <collision name="bracelet_link_collision">
      <origin xyz="0 0 -0.0307625" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.061525"/></geometry>
      <drake:proximity_properties>
        <drake:compliant_hydroelastic/>
        <drake:hydroelastic_modulus value="5e7"/>
        <drake:mesh_resolution_hint value="0.03"/>
        <drake:mu_dynamic value="0.5"/>
        <drake:mu_static value="0.5"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <link name="end_effector_link"/>

  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0.15643" rpy="3.14159265 0 0"/>
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185" upper="6.283185" velocity="1.3963" effort="105"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <origin xyz="0 0.005375 -0.12838" rpy="1.57079633 0 0"/>
    <parent link="shoulder_link"/>
    <child link="half_arm_1_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.2497" upper="2.2497" velocity="1.3963" effort="105"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <origin xyz="0 -0.21038 -0.006375" rpy="-1.57079633 0 0"/>
    <parent link="half_arm_1_link"/>
    <child link="half_arm_2_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185" upper="6.283185" velocity="1.3963" effort="105"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <origin xyz="0 0.006375 -0.21038" rpy="1.57079633 0 0"/>
    <parent link="half_arm_2_link"/>
    <child link="forearm_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5796" upper="2.5796" velocity="1.3963" effort="105"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <origin xyz="0 -0.20843 -0.006375" rpy="-1.57079633 0 0"/>
    <parent link="forearm_link"/>
    <child link="spherical_wrist_1_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185" upper="6.283185" velocity="1.2218" effort="52"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <origin xyz="0 0.00017505 -0.10593" rpy="1.57079633 0 0"/>
    <parent link="spherical_wrist_1_link"/>
    <child link="spherical_wrist_2_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0996" upper="2.0996" velocity="1.2218" effort="52"/>
  </joint>
  <joint name="joint_7" type="revolute">
    <origin xyz="0 -0.10593 -0.00017505" rpy="-1.57079633 0 0"/>
    <parent link="spherical_wrist_2_link"/>
    <child link="bracelet_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185" upper="6.283185" velocity="1.2218" effort="52"/>
  </joint>
  <joint name="end_effector" type="fixed">
    <origin xyz="0 0 -0.061525" rpy="3.14159265 0 0"/>
    <parent link="bracelet_link"/>
    <child link="end_effector_link"/>
  </joint>
  <transmission name="joint_1_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_1"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="joint_1_actuator">
      <mechanicalReduction>1</mechanicalReduction>
      <drake:rotor_inertia value="1.0e-5"/>
      <drake:gear_ratio value="100"/>
      <drake:controller_gains p="100000" d="2000"/>
    </actuator>
  </transmission>
  <transmission name="joint_2_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_2"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="joint_2_actuator">
      <mechanicalReduction>1</mechanicalReduction>
      <drake:rotor_inertia value="1.0e-5"/>
      <drake:gear_ratio value="100"/>
      <drake:controller_gains p="100000" d="2000"/>
    </actuator>
  </transmission>
  <transmission name="joint_3_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_3"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="joint_3_actuator">
      <mechanicalReduction>1</mechanicalReduction>
      <drake:rotor_inertia value="1.0e-5"/>
      <drake:gear_ratio value="100"/>
      <drake:controller_gains p="100000" d="2000"/>
    </actuator>
  </transmission>
  <transmission name="joint_4_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_4"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="joint_4_actuator">
      <mechanicalReduction>1</mechanicalReduction>
      <drake:rotor_inertia value="1.0e-5"/>
      <drake:gear_ratio value="100"/>
      <drake:controller_gains p="100000" d="2000"/>
    </actuator>
  </transmission>
  <transmission name="joint_5_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_5"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="joint_5_actuator">
      <mechanicalReduction>1</mechanicalReduction>
      <drake:rotor_inertia value="4.0e-6"/>
      <drake:gear_ratio value="100"/>
      <drake:controller_gains p="20000" d="400"/>
    </actuator>
  </transmission>
  <transmission name="joint_6_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_6"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="joint_6_actuator">
      <mechanicalReduction>1</mechanicalReduction>
      <drake:rotor_inertia value="4.0e-6"/>
      <drake:gear_ratio value="100"/>
      <drake:controller_gains p="20000" d="400"/>
    </actuator>
  </transmission>
  <transmission name="joint_7_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_7"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="joint_7_actuator">
      <mechanicalReduction>1</mechanicalReduction>
      <drake:rotor_inertia value="4.0e-6"/>
      <drake:gear_ratio value="100"/>
      <drake:controller_gains p="20000" d="400"/>
    </actuator>
  </transmission>
</robot>
