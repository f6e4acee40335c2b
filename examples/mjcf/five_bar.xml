<!-- The paper's planar 5R (Briot & Arakelian, Section 3.1) as MJCF: two hinge chains
     A-B-C and E-D-C closed at the tool point C by a connect equality; motors at A and E.
     The keyframe "crossing" is the working mode whose straight line C0 -> Cf crosses the
     Type-2 locus (the configuration at C0 = (0.1, 0.345)). optsing reads it with
     mechanism: {mjcf: ..., platform: C, actuated: [q1, q2], coordinates: [x, y]}. -->
<mujoco model="five_bar">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="RK4" gravity="0 0 0">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="AB" pos="-0.2 0.0 0">
      <joint name="q1" type="hinge" axis="0 0 1"/>
      <inertial pos="0.125 0 0" mass="2.81" diaginertia="1e-09 0.02 0.02"/>
      <body name="BC" pos="0.25 0.0 0">
        <joint name="elbow_B" type="hinge" axis="0 0 1"/>
        <inertial pos="0.125 0 0" mass="1.41" diaginertia="1e-09 0.01 0.01"/>
        <site name="C" pos="0.25 0 0"/>
      </body>
    </body>
    <body name="ED" pos="0.2 0.0 0">
      <joint name="q2" type="hinge" axis="0 0 1"/>
      <inertial pos="0.125 0 0" mass="2.81" diaginertia="1e-09 0.02 0.02"/>
      <body name="DC" pos="0.25 0.0 0">
        <joint name="elbow_D" type="hinge" axis="0 0 1"/>
        <inertial pos="0.125 0 0" mass="1.41" diaginertia="1e-09 0.01 0.01"/>
        <site name="C_of_DC" pos="0.25 0 0"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect site1="C" site2="C_of_DC" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
  </equality>
  <actuator>
    <motor name="q1" joint="q1"/>
    <motor name="q2" joint="q2"/>
  </actuator>
  <keyframe>
    <key name="crossing" qpos="1.2718627590245664 -0.8336200437971 1.0836246790264061 1.5385907598224118"/>
  </keyframe>
</mujoco>
