<!-- The planar 3-RPR of optsing_problems.planar_3dof as MJCF: the platform a body with two
     slides and a hinge (its planar pose); per leg a cylinder on a base hinge carrying the rod
     on the actuated slide (its position the leg length), closed at the platform's joint by a
     connect equality. The keyframe "start" is the configuration at (x, y, phi) = (0.03, 0.02,
     -0.35), whose line to (-0.03, -0.01, 0.3) crosses the Type-2 locus (phi = 0). Read with
     mechanism: {mjcf: ..., platform: P, actuated: [q1, q2, q3], coordinates: [x, y, yaw]}. -->
<mujoco model="three_rpr">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="RK4" gravity="0.0 0.0 0.0">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="platform">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <joint name="phi" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="2.0" diaginertia="0.02 0.02 0.02"/>
      <site name="P"/>
      <site name="B1" pos="9.184850993605149e-18 0.15 0"/>
      <site name="B2" pos="-0.12990381056766578 -0.07500000000000001 0"/>
      <site name="B3" pos="0.12990381056766576 -0.07500000000000007 0"/>
    </body>
    <body name="cylinder1" pos="3.061616997868383e-17 0.5 0">
      <joint name="a1" type="hinge" axis="0 0 1"/>
      <inertial pos="0.12 0 0" mass="0.8" diaginertia="1e-09 0.006 0.006"/>
      <body name="rod1">
        <joint name="q1" type="slide" axis="1 0 0"/>
        <inertial pos="-0.1 0 0" mass="0.4" diaginertia="1e-09 0.003 0.003"/>
        <site name="B1_of_rod"/>
      </body>
    </body>
    <body name="cylinder2" pos="-0.4330127018922193 -0.25000000000000006 0">
      <joint name="a2" type="hinge" axis="0 0 1"/>
      <inertial pos="0.12 0 0" mass="0.8" diaginertia="1e-09 0.006 0.006"/>
      <body name="rod2">
        <joint name="q2" type="slide" axis="1 0 0"/>
        <inertial pos="-0.1 0 0" mass="0.4" diaginertia="1e-09 0.003 0.003"/>
        <site name="B2_of_rod"/>
      </body>
    </body>
    <body name="cylinder3" pos="0.4330127018922192 -0.2500000000000002 0">
      <joint name="a3" type="hinge" axis="0 0 1"/>
      <inertial pos="0.12 0 0" mass="0.8" diaginertia="1e-09 0.006 0.006"/>
      <body name="rod3">
        <joint name="q3" type="slide" axis="1 0 0"/>
        <inertial pos="-0.1 0 0" mass="0.4" diaginertia="1e-09 0.003 0.003"/>
        <site name="B3_of_rod"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect site1="B1" site2="B1_of_rod" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
    <connect site1="B2" site2="B2_of_rod" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
    <connect site1="B3" site2="B3_of_rod" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
  </equality>
  <actuator>
    <motor name="q1" joint="q1"/>
    <motor name="q2" joint="q2"/>
    <motor name="q3" joint="q3"/>
  </actuator>
  <keyframe>
    <key name="start" qpos="0.03 0.02 -0.35 -1.335106105691511 0.34873544359166664 0.6588316009514766 0.3987151370223552 2.6736443736126594 0.34364532458749897"/>
  </keyframe>
</mujoco>
