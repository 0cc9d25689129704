<mujoco model="floating">
  <!-- a free torso, two legs on ball hips with hinge knees; a free box that is not the robot -->
  <option gravity="0 0 -9.81"/>
  <default><geom type="capsule" size="0.04"/><joint armature="0.02" damping="0.1"/></default>
  <worldbody>
    <body name="torso" pos="0 0 1" quat="0.98 0.1 0.1 0.1">
      <freejoint name="root"/>
      <geom type="box" size="0.1 0.15 0.2"/>
      <body name="left_thigh" pos="0 0.1 -0.2">
        <joint name="left_hip" type="ball"/>
        <geom fromto="0 0 0 0 0 -0.4"/>
        <body name="left_shin" pos="0 0 -0.4"><joint name="left_knee" axis="0 1 0" pos="0 0 0.02"/><geom fromto="0 0 0 0.05 0 -0.4"/></body>
      </body>
      <body name="right_thigh" pos="0 -0.1 -0.2">
        <joint name="right_hip" type="ball" pos="0 0 0.01"/>
        <geom fromto="0 0 0 0 0 -0.4"/>
        <body name="right_shin" pos="0 0 -0.4"><joint name="right_knee" axis="0 1 0" ref="10"/><geom fromto="0 0 0 0 0 -0.4"/></body>
      </body>
    </body>
  </worldbody>
</mujoco>
