<?xml version="1.0"?>
<!-- Arachne: a radial hexapod with Dynamixel AX-12A servos. Figures and their sources:
     robots/arachne/README.md. -->
<robot name="arachne">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.75"/>
      <inertia ixx="0.001675" ixy="0" ixz="0" iyy="0.001675" iyz="0" izz="0.0030375"/>
    </inertial>
    <visual><geometry><cylinder radius="0.09" length="0.05"/></geometry></visual>
    <collision><geometry><cylinder radius="0.09" length="0.05"/></geometry></collision>
  </link>
  <joint name="lf_coxa_joint" type="revolute">
    <parent link="base_link"/>
    <child link="lf_coxa"/>
    <origin xyz="0.0866025 0.05 0" rpy="0 0 0.523599"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="lf_coxa">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="1.42917e-05" ixy="0" ixz="0" iyy="2.17292e-05" iyz="0" izz="2.17292e-05"/>
    </inertial>
  </link>
  <joint name="lf_femur_joint" type="revolute">
    <parent link="lf_coxa"/>
    <child link="lf_femur"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="lf_femur">
    <inertial>
      <origin xyz="0.039 0 0" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="1.63333e-05" ixy="0" ixz="0" iyy="3.63333e-05" iyz="0" izz="3.63333e-05"/>
    </inertial>
    <visual><origin xyz="0.0325 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.065"/></geometry></visual>
    <collision><origin xyz="0.0325 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.041"/></geometry></collision>
  </link>
  <joint name="lf_tibia_joint" type="revolute">
    <parent link="lf_femur"/>
    <child link="lf_tibia"/>
    <origin xyz="0.065 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.9" upper="1" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="lf_tibia">
    <inertial>
      <origin xyz="0 0 -0.052" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="5.76667e-05" ixy="0" ixz="0" iyy="5.76667e-05" iyz="0" izz="2.66667e-06"/>
    </inertial>
    <visual><origin xyz="0 0 -0.065"/><geometry><cylinder radius="0.0084" length="0.13"/></geometry></visual>
    <collision><origin xyz="0 0 -0.0575"/><geometry><cylinder radius="0.0084" length="0.115"/></geometry></collision>
  </link>
  <joint name="lf_foot_joint" type="fixed">
    <parent link="lf_tibia"/>
    <child link="lf_foot"/>
    <origin xyz="0 0 -0.13"/>
  </joint>
  <link name="lf_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
    <collision><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="lm_coxa_joint" type="revolute">
    <parent link="base_link"/>
    <child link="lm_coxa"/>
    <origin xyz="6.12323e-18 0.1 0" rpy="0 0 1.5708"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="lm_coxa">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="1.42917e-05" ixy="0" ixz="0" iyy="2.17292e-05" iyz="0" izz="2.17292e-05"/>
    </inertial>
  </link>
  <joint name="lm_femur_joint" type="revolute">
    <parent link="lm_coxa"/>
    <child link="lm_femur"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="lm_femur">
    <inertial>
      <origin xyz="0.039 0 0" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="1.63333e-05" ixy="0" ixz="0" iyy="3.63333e-05" iyz="0" izz="3.63333e-05"/>
    </inertial>
    <visual><origin xyz="0.0325 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.065"/></geometry></visual>
    <collision><origin xyz="0.0325 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.041"/></geometry></collision>
  </link>
  <joint name="lm_tibia_joint" type="revolute">
    <parent link="lm_femur"/>
    <child link="lm_tibia"/>
    <origin xyz="0.065 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.9" upper="1" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="lm_tibia">
    <inertial>
      <origin xyz="0 0 -0.052" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="5.76667e-05" ixy="0" ixz="0" iyy="5.76667e-05" iyz="0" izz="2.66667e-06"/>
    </inertial>
    <visual><origin xyz="0 0 -0.065"/><geometry><cylinder radius="0.0084" length="0.13"/></geometry></visual>
    <collision><origin xyz="0 0 -0.0575"/><geometry><cylinder radius="0.0084" length="0.115"/></geometry></collision>
  </link>
  <joint name="lm_foot_joint" type="fixed">
    <parent link="lm_tibia"/>
    <child link="lm_foot"/>
    <origin xyz="0 0 -0.13"/>
  </joint>
  <link name="lm_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
    <collision><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="lr_coxa_joint" type="revolute">
    <parent link="base_link"/>
    <child link="lr_coxa"/>
    <origin xyz="-0.0866025 0.05 0" rpy="0 0 2.61799"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="lr_coxa">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="1.42917e-05" ixy="0" ixz="0" iyy="2.17292e-05" iyz="0" izz="2.17292e-05"/>
    </inertial>
  </link>
  <joint name="lr_femur_joint" type="revolute">
    <parent link="lr_coxa"/>
    <child link="lr_femur"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="lr_femur">
    <inertial>
      <origin xyz="0.039 0 0" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="1.63333e-05" ixy="0" ixz="0" iyy="3.63333e-05" iyz="0" izz="3.63333e-05"/>
    </inertial>
    <visual><origin xyz="0.0325 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.065"/></geometry></visual>
    <collision><origin xyz="0.0325 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.041"/></geometry></collision>
  </link>
  <joint name="lr_tibia_joint" type="revolute">
    <parent link="lr_femur"/>
    <child link="lr_tibia"/>
    <origin xyz="0.065 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.9" upper="1" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="lr_tibia">
    <inertial>
      <origin xyz="0 0 -0.052" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="5.76667e-05" ixy="0" ixz="0" iyy="5.76667e-05" iyz="0" izz="2.66667e-06"/>
    </inertial>
    <visual><origin xyz="0 0 -0.065"/><geometry><cylinder radius="0.0084" length="0.13"/></geometry></visual>
    <collision><origin xyz="0 0 -0.0575"/><geometry><cylinder radius="0.0084" length="0.115"/></geometry></collision>
  </link>
  <joint name="lr_foot_joint" type="fixed">
    <parent link="lr_tibia"/>
    <child link="lr_foot"/>
    <origin xyz="0 0 -0.13"/>
  </joint>
  <link name="lr_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
    <collision><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="rf_coxa_joint" type="revolute">
    <parent link="base_link"/>
    <child link="rf_coxa"/>
    <origin xyz="0.0866025 -0.05 0" rpy="0 0 -0.523599"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="rf_coxa">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="1.42917e-05" ixy="0" ixz="0" iyy="2.17292e-05" iyz="0" izz="2.17292e-05"/>
    </inertial>
  </link>
  <joint name="rf_femur_joint" type="revolute">
    <parent link="rf_coxa"/>
    <child link="rf_femur"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="rf_femur">
    <inertial>
      <origin xyz="0.039 0 0" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="1.63333e-05" ixy="0" ixz="0" iyy="3.63333e-05" iyz="0" izz="3.63333e-05"/>
    </inertial>
    <visual><origin xyz="0.0325 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.065"/></geometry></visual>
    <collision><origin xyz="0.0325 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.041"/></geometry></collision>
  </link>
  <joint name="rf_tibia_joint" type="revolute">
    <parent link="rf_femur"/>
    <child link="rf_tibia"/>
    <origin xyz="0.065 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.9" upper="1" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="rf_tibia">
    <inertial>
      <origin xyz="0 0 -0.052" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="5.76667e-05" ixy="0" ixz="0" iyy="5.76667e-05" iyz="0" izz="2.66667e-06"/>
    </inertial>
    <visual><origin xyz="0 0 -0.065"/><geometry><cylinder radius="0.0084" length="0.13"/></geometry></visual>
    <collision><origin xyz="0 0 -0.0575"/><geometry><cylinder radius="0.0084" length="0.115"/></geometry></collision>
  </link>
  <joint name="rf_foot_joint" type="fixed">
    <parent link="rf_tibia"/>
    <child link="rf_foot"/>
    <origin xyz="0 0 -0.13"/>
  </joint>
  <link name="rf_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
    <collision><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="rm_coxa_joint" type="revolute">
    <parent link="base_link"/>
    <child link="rm_coxa"/>
    <origin xyz="6.12323e-18 -0.1 0" rpy="0 0 -1.5708"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="rm_coxa">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="1.42917e-05" ixy="0" ixz="0" iyy="2.17292e-05" iyz="0" izz="2.17292e-05"/>
    </inertial>
  </link>
  <joint name="rm_femur_joint" type="revolute">
    <parent link="rm_coxa"/>
    <child link="rm_femur"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="rm_femur">
    <inertial>
      <origin xyz="0.039 0 0" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="1.63333e-05" ixy="0" ixz="0" iyy="3.63333e-05" iyz="0" izz="3.63333e-05"/>
    </inertial>
    <visual><origin xyz="0.0325 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.065"/></geometry></visual>
    <collision><origin xyz="0.0325 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.041"/></geometry></collision>
  </link>
  <joint name="rm_tibia_joint" type="revolute">
    <parent link="rm_femur"/>
    <child link="rm_tibia"/>
    <origin xyz="0.065 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.9" upper="1" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="rm_tibia">
    <inertial>
      <origin xyz="0 0 -0.052" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="5.76667e-05" ixy="0" ixz="0" iyy="5.76667e-05" iyz="0" izz="2.66667e-06"/>
    </inertial>
    <visual><origin xyz="0 0 -0.065"/><geometry><cylinder radius="0.0084" length="0.13"/></geometry></visual>
    <collision><origin xyz="0 0 -0.0575"/><geometry><cylinder radius="0.0084" length="0.115"/></geometry></collision>
  </link>
  <joint name="rm_foot_joint" type="fixed">
    <parent link="rm_tibia"/>
    <child link="rm_foot"/>
    <origin xyz="0 0 -0.13"/>
  </joint>
  <link name="rm_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
    <collision><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="rr_coxa_joint" type="revolute">
    <parent link="base_link"/>
    <child link="rr_coxa"/>
    <origin xyz="-0.0866025 -0.05 0" rpy="0 0 -2.61799"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="rr_coxa">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="1.42917e-05" ixy="0" ixz="0" iyy="2.17292e-05" iyz="0" izz="2.17292e-05"/>
    </inertial>
  </link>
  <joint name="rr_femur_joint" type="revolute">
    <parent link="rr_coxa"/>
    <child link="rr_femur"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="rr_femur">
    <inertial>
      <origin xyz="0.039 0 0" rpy="0 0 0"/>
      <mass value="0.08"/>
      <inertia ixx="1.63333e-05" ixy="0" ixz="0" iyy="3.63333e-05" iyz="0" izz="3.63333e-05"/>
    </inertial>
    <visual><origin xyz="0.0325 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.065"/></geometry></visual>
    <collision><origin xyz="0.0325 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.012" length="0.041"/></geometry></collision>
  </link>
  <joint name="rr_tibia_joint" type="revolute">
    <parent link="rr_femur"/>
    <child link="rr_tibia"/>
    <origin xyz="0.065 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.9" upper="1" effort="1.5" velocity="6.17"/>
  </joint>
  <link name="rr_tibia">
    <inertial>
      <origin xyz="0 0 -0.052" rpy="0 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="5.76667e-05" ixy="0" ixz="0" iyy="5.76667e-05" iyz="0" izz="2.66667e-06"/>
    </inertial>
    <visual><origin xyz="0 0 -0.065"/><geometry><cylinder radius="0.0084" length="0.13"/></geometry></visual>
    <collision><origin xyz="0 0 -0.0575"/><geometry><cylinder radius="0.0084" length="0.115"/></geometry></collision>
  </link>
  <joint name="rr_foot_joint" type="fixed">
    <parent link="rr_tibia"/>
    <child link="rr_foot"/>
    <origin xyz="0 0 -0.13"/>
  </joint>
  <link name="rr_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.005"/>
      <inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/>
    </inertial>
    <collision><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
</robot>
