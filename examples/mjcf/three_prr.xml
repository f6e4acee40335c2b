<!-- A planar 3-PRR parallel manipulator, given only as this MJCF file (no optsing declaration
     covers it): three carriages slide along radial rails through the base centre at 90, 210
     and 330 degrees (the actuated slides s1, s2, s3, forces in N); on each a link of 0.3 m
     turns about a hinge (r1, r2, r3) and meets the triangular platform (circumradius 0.1 m)
     at its joint B_i, closed by a connect equality. The platform is a body with two slides
     and a hinge (its planar pose x, y, phi). Type-2 singular where the three links' lines
     are concurrent: with the platform centred, at phi = 0. The keyframe "start" is the
     configuration at (x, y, phi) = (0.02, 0.01, -0.3), the carriages outside the platform's
     joints. Horizontal plane: no gravity. Read with mechanism: {mjcf: ..., platform: P,
     actuated: [s1, s2, s3], coordinates: [x, y, yaw]}. -->
<mujoco model="three_prr">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="RK4" gravity="0 0 0">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="platform">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <joint name="phi" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1.0" diaginertia="0.005 0.005 0.005"/>
      <site name="P"/>
      <site name="B1" pos="6.123233995736766e-18 0.1 0"/>
      <site name="B2" pos="-0.08660254037844387 -0.05000000000000002 0"/>
      <site name="B3" pos="0.08660254037844384 -0.050000000000000044 0"/>
    </body>
    <body name="carriage1">
      <joint name="s1" type="slide" axis="6.123233995736766e-17 1.0 0"/>
      <inertial pos="0 0 0" mass="1.0" diaginertia="0.001 0.001 0.001"/>
      <body name="link1">
        <joint name="r1" type="hinge" axis="0 0 1"/>
        <inertial pos="0.15 0 0" mass="0.5" diaginertia="1e-09 0.004 0.004"/>
        <site name="B1_of_link" pos="0.3 0 0"/>
      </body>
    </body>
    <body name="carriage2">
      <joint name="s2" type="slide" axis="-0.8660254037844386 -0.5000000000000001 0"/>
      <inertial pos="0 0 0" mass="1.0" diaginertia="0.001 0.001 0.001"/>
      <body name="link2">
        <joint name="r2" type="hinge" axis="0 0 1"/>
        <inertial pos="0.15 0 0" mass="0.5" diaginertia="1e-09 0.004 0.004"/>
        <site name="B2_of_link" pos="0.3 0 0"/>
      </body>
    </body>
    <body name="carriage3">
      <joint name="s3" type="slide" axis="0.8660254037844384 -0.5000000000000004 0"/>
      <inertial pos="0 0 0" mass="1.0" diaginertia="0.001 0.001 0.001"/>
      <body name="link3">
        <joint name="r3" type="hinge" axis="0 0 1"/>
        <inertial pos="0.15 0 0" mass="0.5" diaginertia="1e-09 0.004 0.004"/>
        <site name="B3_of_link" pos="0.3 0 0"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect site1="B1" site2="B1_of_link" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
    <connect site1="B2" site2="B2_of_link" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
    <connect site1="B3" site2="B3_of_link" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
  </equality>
  <actuator>
    <motor name="s1" joint="s1"/>
    <motor name="s2" joint="s2"/>
    <motor name="s3" joint="s3"/>
  </actuator>
  <keyframe>
    <key name="start" qpos="0.02 0.01 -0.3 0.4014130115722484 -1.4048625009233608 0.3718836408130618 0.6177788573374671 0.40765637415769407 2.6543077473920156"/>
  </keyframe>
</mujoco>
