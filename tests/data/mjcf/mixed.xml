<mujoco model="mixed">
  <compiler angle="radian"/>
  <option gravity="0.3 -1 -9.81"/>
  <default><joint damping="0.05" armature="0.01"/><geom type="capsule" size="0.04"/></default>
  <worldbody>
    <body name="base" pos="0.1 0.2 0.3" euler="0.3 0.2 0.1">
      <geom size="0.1" type="sphere"/>
      <body name="upper" pos="0 0 0.2" quat="0.9 0.1 0.3 0.2">
        <joint name="yaw" axis="0 0 1" pos="0 0 -0.05" ref="0.4"/>
        <joint name="pitch" axis="0 1 0" pos="0.02 0 0" frictionloss="0.2"/>
        <geom fromto="0 0 0 0.3 0 0"/>
        <body name="slider" pos="0.3 0 0">
          <joint name="slide" type="slide" axis="1 0.5 0" ref="0.05" damping="0.3"/>
          <geom fromto="0 0 0 0 0 -0.2" mass="0.7"/>
          <body name="ball" pos="0 0 -0.2">
            <joint name="wrist" type="ball" pos="0 0 0.01" damping="0.02"/>
            <geom type="box" size="0.05 0.03 0.02" pos="0.01 0.02 -0.05" euler="0.2 0.4 0.1"/>
            <body name="hand" pos="0 0 -0.1"><geom type="sphere" size="0.03" pos="0.01 0 0"/>
              <site name="tcp" pos="0 0 -0.05" euler="0 1.5707963267948966 0"/></body>
          </body>
        </body>
      </body>
      <body name="other" pos="0 0.3 0">
        <joint name="side" axis="1 0 0"/>
        <geom fromto="0 0 0 0 0.2 0"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="yaw" gear="50" armature="0.001" damping="0.0002"/>
    <position joint="pitch" kp="10" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
