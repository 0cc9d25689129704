<mujoco model="loops">
  <compiler angle="degree"/>
  <default><geom type="capsule" size="0.02"/><joint axis="0 1 0" damping="0.01"/></default>
  <worldbody>
    <body name="crank">
      <joint name="crank"/>
      <geom fromto="0 0 0 0 0 0.2"/>
      <body name="coupler" pos="0 0 0.2">
        <joint name="coupler"/>
        <geom fromto="0 0 0 0.5 0 0"/>
        <body name="rocker" pos="0.5 0 0">
          <joint name="rocker"/>
          <geom fromto="0 0 0 0 0 -0.2"/>
        </body>
      </body>
    </body>
    <body name="post" pos="0.5 0 0"><geom type="sphere" size="0.03"/></body>
    <body name="weld_arm" pos="-0.5 0 0">
      <joint name="w1" axis="0 0 1"/>
      <geom fromto="0 0 0 0.2 0 0"/>
      <body name="weld_tip" pos="0.2 0 0"><joint name="w2" axis="1 0 0"/><geom fromto="0 0 0 0 0.1 0"/></body>
    </body>
    <body name="anchor" pos="-0.3 0.05 0" euler="10 20 30"/>
  </worldbody>
  <equality>
    <connect name="close" body1="rocker" body2="post" anchor="0 0 -0.2"/>
    <weld name="hold" body1="weld_tip" body2="anchor"/>
  </equality>
</mujoco>
