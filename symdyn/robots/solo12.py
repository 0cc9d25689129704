"""Solo-12, the Open Dynamic Robot Initiative's quadruped, on a floating base (Pinocchio's free-flyer).

Source: the URDF `solo12.urdf` of ODRI's `robot_properties_solo` (BSD-3-Clause), as shipped in
example-robot-data 6.0.0 (`solo_description/robots/solo12.urdf`), with its visual, collision and
contact elements left out: masses, centres of mass, inertias, joint placements and limits as there.
The base link floats: q = (p_x, p_y, p_z, quat_x, quat_y, quat_z, quat_w, 12 joint angles) (nq = 19),
v = (base linear and angular velocity in the base frame, 12 joint rates) (nv = 18). The 12 joints
are FL, FR, HL, HR (front/hind, left/right) x HAA, HFE, KFE, depth-first with siblings by name,
Pinocchio's order; the tool frame is the front-left foot (FL_FOOT), the other feet are named frames.
"""

from ..io.urdf import parse_urdf

DESCRIPTION = "Solo-12 quadruped on a floating base (nq 19, nv 18), ODRI robot_properties_solo URDF parameters"

FEET = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")

URDF = """\
<robot name="solo12">
  <link name="base_link">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="1.16115091"/>
      <inertia ixx="0.00578574" ixy="0.0" ixz="0.0" iyy="0.01938108" iyz="0.0" izz="0.02476124"/>
    </inertial>
  </link>
  <joint name="FL_HAA" type="revolute">
    <parent link="base_link"/>
    <child link="FL_SHOULDER"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <axis xyz="1 0 0"/>
    <origin rpy="0 0 0" xyz="0.1946 0.0875 0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FL_SHOULDER">
    <inertial>
      <mass value="0.14853845"/>
      <origin rpy="0 0 0" xyz="-0.07870700 0.01 0."/>
      <inertia ixx="0.00003024" ixy="0.00004671" ixz="0.0" iyy="0.00041193" iyz="0.0" izz="0.00041107"/>
    </inertial>
  </link>
  <joint name="FL_HFE" type="revolute">
    <parent link="FL_SHOULDER"/>
    <child link="FL_UPPER_LEG"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <axis xyz="0 1 0"/>
    <origin rpy="0 0 0" xyz="0 0.014 0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FL_UPPER_LEG">
    <inertial>
      <origin rpy="0 0 0" xyz="0.00001377 0.01935853 -0.07870700"/>
      <mass value="0.14853845"/>
      <inertia ixx="0.00041107" ixy="0.0" ixz="0.0" iyy="0.00041193" iyz="0.00004671" izz="0.00003024"/>
    </inertial>
  </link>
  <joint name="FL_KFE" type="revolute">
    <parent link="FL_UPPER_LEG"/>
    <child link="FL_LOWER_LEG"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <axis xyz="0 1 0"/>
    <origin rpy="0 0 0" xyz="0 0.03745 -0.16"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FL_LOWER_LEG">
    <inertial>
      <origin rpy="0 0 0" xyz="0.0 0.00787644 -0.08928215"/>
      <mass value="0.03070001"/>
      <inertia ixx="0.00012024" ixy="0.0" ixz="0.0" iyy="0.00012029" iyz="0.00000305" izz="0.00000216"/>
    </inertial>
  </link>
  <joint name="FL_ANKLE" type="fixed">
    <parent link="FL_LOWER_LEG"/>
    <child link="FL_FOOT"/>
    <origin rpy="0 0 0" xyz="0 0.008 -0.16"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FL_FOOT">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.00035767"/>
      <mass value="0.00693606"/>
      <inertia ixx="0.00000057" ixy="0.0" ixz="0.0" iyy="0.00000084" iyz="0.0" izz="0.00000053"/>
    </inertial>
  </link>
  <joint name="FR_HAA" type="revolute">
    <parent link="base_link"/>
    <child link="FR_SHOULDER"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <axis xyz="1 0 0"/>
    <origin rpy="0 0 0" xyz="0.1946 -0.0875 0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FR_SHOULDER">
    <inertial>
      <mass value="0.14853845"/>
      <origin rpy="0 0 0" xyz="-0.07870700 -0.01 0."/>
      <inertia ixx="0.00003024" ixy="-0.00004671" ixz="0.0" iyy="0.00041193" iyz="0.0" izz="0.00041107"/>
    </inertial>
  </link>
  <joint name="FR_HFE" type="revolute">
    <parent link="FR_SHOULDER"/>
    <child link="FR_UPPER_LEG"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <axis xyz="0 1 0"/>
    <origin rpy="0 0 0" xyz="0 -0.014 0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FR_UPPER_LEG">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.00001377 -0.01935853 -0.07870700"/>
      <mass value="0.14853845"/>
      <inertia ixx="0.00041107" ixy="0.0" ixz="0.0" iyy="0.00041193" iyz="-0.00004671" izz="0.00003024"/>
    </inertial>
  </link>
  <joint name="FR_KFE" type="revolute">
    <parent link="FR_UPPER_LEG"/>
    <child link="FR_LOWER_LEG"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <axis xyz="0 1 0"/>
    <origin rpy="0 0 0" xyz="0 -0.03745 -0.16"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FR_LOWER_LEG">
    <inertial>
      <origin rpy="0 0 0" xyz="0.0 -0.00787644 -0.08928215"/>
      <mass value="0.03070001"/>
      <inertia ixx="0.00012024" ixy="0.0" ixz="0.0" iyy="0.00012029" iyz="-0.00000305" izz="0.00000216"/>
    </inertial>
  </link>
  <joint name="FR_ANKLE" type="fixed">
    <parent link="FR_LOWER_LEG"/>
    <child link="FR_FOOT"/>
    <origin rpy="0 0 0" xyz="0 -0.008 -0.16"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FR_FOOT">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.00035767"/>
      <mass value="0.00693606"/>
      <inertia ixx="0.00000057" ixy="0.0" ixz="0.0" iyy="0.00000084" iyz="0.0" izz="0.00000053"/>
    </inertial>
  </link>
  <joint name="HL_HAA" type="revolute">
    <parent link="base_link"/>
    <child link="HL_SHOULDER"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <axis xyz="1 0 0"/>
    <origin rpy="0 0 0" xyz="-0.1946 0.0875 0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="HL_SHOULDER">
    <inertial>
      <mass value="0.14853845"/>
      <origin rpy="0 0 0" xyz="0.07870700 0.01 0."/>
      <inertia ixx="0.00003024" ixy="0.00004671" ixz="0.0" iyy="0.00041193" iyz="0.0" izz="0.00041107"/>
    </inertial>
  </link>
  <joint name="HL_HFE" type="revolute">
    <parent link="HL_SHOULDER"/>
    <child link="HL_UPPER_LEG"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <axis xyz="0 1 0"/>
    <origin rpy="0 0 0" xyz="0 0.014 0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="HL_UPPER_LEG">
    <inertial>
      <origin rpy="0 0 0" xyz="0.00001377 0.01935853 -0.07870700"/>
      <mass value="0.14853845"/>
      <inertia ixx="0.00041107" ixy="0.0" ixz="0.0" iyy="0.00041193" iyz="0.00004671" izz="0.00003024"/>
    </inertial>
  </link>
  <joint name="HL_KFE" type="revolute">
    <parent link="HL_UPPER_LEG"/>
    <child link="HL_LOWER_LEG"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <axis xyz="0 1 0"/>
    <origin rpy="0 0 0" xyz="0 0.03745 -0.16"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="HL_LOWER_LEG">
    <inertial>
      <origin rpy="0 0 0" xyz="0.0 0.00787644 -0.08928215"/>
      <mass value="0.03070001"/>
      <inertia ixx="0.00012024" ixy="0.0" ixz="0.0" iyy="0.00012029" iyz="0.00000305" izz="0.00000216"/>
    </inertial>
  </link>
  <joint name="HL_ANKLE" type="fixed">
    <parent link="HL_LOWER_LEG"/>
    <child link="HL_FOOT"/>
    <origin rpy="0 0 0" xyz="0 0.008 -0.16"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="HL_FOOT">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.00035767"/>
      <mass value="0.00693606"/>
      <inertia ixx="0.00000057" ixy="0.0" ixz="0.0" iyy="0.00000084" iyz="0.0" izz="0.00000053"/>
    </inertial>
  </link>
  <joint name="HR_HAA" type="revolute">
    <parent link="base_link"/>
    <child link="HR_SHOULDER"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <axis xyz="1 0 0"/>
    <origin rpy="0 0 0" xyz="-0.1946 -0.0875 0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="HR_SHOULDER">
    <inertial>
      <mass value="0.14853845"/>
      <origin rpy="0 0 0" xyz="0.07870700 -0.01 0."/>
      <inertia ixx="0.00003024" ixy="-0.00004671" ixz="0.0" iyy="0.00041193" iyz="0.0" izz="0.00041107"/>
    </inertial>
  </link>
  <joint name="HR_HFE" type="revolute">
    <parent link="HR_SHOULDER"/>
    <child link="HR_UPPER_LEG"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <axis xyz="0 1 0"/>
    <origin rpy="0 0 0" xyz="0 -0.014 0"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="HR_UPPER_LEG">
    <inertial>
      <origin rpy="0 0 0" xyz="-0.00001377 -0.01935853 -0.07870700"/>
      <mass value="0.14853845"/>
      <inertia ixx="0.00041107" ixy="0.0" ixz="0.0" iyy="0.00041193" iyz="-0.00004671" izz="0.00003024"/>
    </inertial>
  </link>
  <joint name="HR_KFE" type="revolute">
    <parent link="HR_UPPER_LEG"/>
    <child link="HR_LOWER_LEG"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <axis xyz="0 1 0"/>
    <origin rpy="0 0 0" xyz="0 -0.03745 -0.16"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="HR_LOWER_LEG">
    <inertial>
      <origin rpy="0 0 0" xyz="0.0 -0.00787644 -0.08928215"/>
      <mass value="0.03070001"/>
      <inertia ixx="0.00012024" ixy="0.0" ixz="0.0" iyy="0.00012029" iyz="-0.00000305" izz="0.00000216"/>
    </inertial>
  </link>
  <joint name="HR_ANKLE" type="fixed">
    <parent link="HR_LOWER_LEG"/>
    <child link="HR_FOOT"/>
    <origin rpy="0 0 0" xyz="0 -0.008 -0.16"/>
    <limit effort="1000" lower="-10" upper="10" velocity="1000"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="HR_FOOT">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.00035767"/>
      <mass value="0.00693606"/>
      <inertia ixx="0.00000057" ixy="0.0" ixz="0.0" iyy="0.00000084" iyz="0.0" izz="0.00000053"/>
    </inertial>
  </link>
</robot>
"""


def build():
    robot = parse_urdf(URDF, filename="solo12.urdf", tips=FEET, floating=True)
    return robot.replace(source=DESCRIPTION)
