<mujoco model="gripper">
  <worldbody>
    <body name="palm"><joint name="lift" type="slide" axis="0 0 1"/><geom type="box" size="0.05 0.05 0.02"/>
      <body name="left" pos="0.03 0 0"><joint name="left" type="slide" axis="1 0 0" ref="0.01"/><geom type="box" size="0.01 0.01 0.04" mass="0.1"/></body>
      <body name="right" pos="-0.03 0 0"><joint name="right" type="slide" axis="1 0 0" ref="-0.02"/><geom type="box" size="0.01 0.01 0.04" mass="0.1"/></body>
      <body name="locked" pos="0 0.03 0"><joint name="locked" axis="1 0 0"/><geom type="box" size="0.01 0.01 0.04" mass="0.1"/></body>
    </body>
  </worldbody>
  <equality><joint joint1="right" joint2="left" polycoef="0.003 -1 0 0 0"/><joint joint1="locked" polycoef="0.3 0 0 0 0"/></equality>
</mujoco>
