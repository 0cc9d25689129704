<mujoco model="inertial">
  <compiler angle="radian"/>
  <worldbody>
    <body name="l1" pos="0 0 0.1">
      <joint name="j1" axis="0 0 1"/>
      <inertial pos="0.05 0.01 0.02" mass="2" diaginertia="0.02 0.03 0.04"/>
      <body name="l2" pos="0.2 0 0" euler="1.5707963267948966 0 0">
        <joint name="j2" axis="0 0 1"/>
        <inertial pos="0.1 0 0" quat="0.9 0.1 0.2 0.3" mass="1" diaginertia="0.01 0.02 0.025"/>
        <body name="l3" pos="0.3 0 0">
          <joint name="j3" type="slide" axis="1 0 0"/>
          <inertial pos="0 0.02 0" mass="0.5" fullinertia="0.003 0.004 0.005 0.0001 0.0002 0.0003"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
