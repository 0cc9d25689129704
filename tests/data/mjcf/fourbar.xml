<mujoco model="fourbar">
  <!-- a planar four-bar (crank 0.2, coupler 0.5, rocker 0.3, ground 0.4) closed by a connect equality -->
  <compiler angle="radian"/>
  <default><geom type="capsule" size="0.01"/><joint axis="0 1 0"/></default>
  <worldbody>
    <body name="crank">
      <joint name="crank"/>
      <geom fromto="0 0 0 0 0 0.2"/>
      <body name="coupler" pos="0 0 0.2">
        <joint name="coupler"/>
        <geom fromto="0 0 0 0.4 0 0.1"/>
        <body name="rocker" pos="0.4 0 0.1">
          <joint name="rocker"/>
          <geom fromto="0 0 0 0 0 -0.3"/>
        </body>
      </body>
    </body>
  </worldbody>
  <equality><connect name="ground" body1="rocker" body2="world" anchor="0 0 -0.3"/></equality>
  <actuator><motor name="drive" joint="crank" gear="10"/></actuator>
</mujoco>
