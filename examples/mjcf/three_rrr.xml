<!-- The planar 3-RRR of optsing_problems.planar_3dof as MJCF: the platform a body with two
     slides and a hinge (its planar pose), three hinge chains A_i-C_i-B_i closed at the
     platform's joints by connect equalities; motors at the A_i. The keyframe "crossing" is
     the configuration at (x, y, phi) = (0.02, 0.01, 0.3), in the working mode whose line to
     (-0.02, 0, 0.9) crosses the Type-2 locus. Read with mechanism: {mjcf: ..., platform: P,
     actuated: [q1, q2, q3], coordinates: [x, y, yaw]}. -->
<mujoco model="three_rrr">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="RK4" gravity="0.0 0.0 0.0">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="platform">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <joint name="phi" type="hinge" axis="0 0 1"/>
      <inertial pos="0.0 0 0" mass="1.5" diaginertia="0.012 0.012 0.012"/>
      <site name="P"/>
      <site name="B1" pos="9.184850993605149e-18 0.15 0"/>
      <site name="B2" pos="-0.12990381056766578 -0.07500000000000001 0"/>
      <site name="B3" pos="0.12990381056766576 -0.07500000000000007 0"/>
    </body>
    <body name="proximal1" pos="3.061616997868383e-17 0.5 0">
      <joint name="q1" type="hinge" axis="0 0 1"/>
      <inertial pos="0.15 0 0" mass="0.6" diaginertia="0.005 0.005 0.005"/>
      <body name="distal1" pos="0.3 0 0">
        <joint name="elbow1" type="hinge" axis="0 0 1"/>
        <inertial pos="0.15 0 0" mass="0.4" diaginertia="0.003 0.003 0.003"/>
        <site name="B1_of_distal" pos="0.3 0 0"/>
      </body>
    </body>
    <body name="proximal2" pos="-0.4330127018922193 -0.25000000000000006 0">
      <joint name="q2" type="hinge" axis="0 0 1"/>
      <inertial pos="0.15 0 0" mass="0.6" diaginertia="0.005 0.005 0.005"/>
      <body name="distal2" pos="0.3 0 0">
        <joint name="elbow2" type="hinge" axis="0 0 1"/>
        <inertial pos="0.15 0 0" mass="0.4" diaginertia="0.003 0.003 0.003"/>
        <site name="B2_of_distal" pos="0.3 0 0"/>
      </body>
    </body>
    <body name="proximal3" pos="0.4330127018922192 -0.2500000000000002 0">
      <joint name="q3" type="hinge" axis="0 0 1"/>
      <inertial pos="0.15 0 0" mass="0.6" diaginertia="0.005 0.005 0.005"/>
      <body name="distal3" pos="0.3 0 0">
        <joint name="elbow3" type="hinge" axis="0 0 1"/>
        <inertial pos="0.15 0 0" mass="0.4" diaginertia="0.003 0.003 0.003"/>
        <site name="B3_of_distal" pos="0.3 0 0"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect site1="B1" site2="B1_of_distal" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
    <connect site1="B2" site2="B2_of_distal" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
    <connect site1="B3" site2="B3_of_distal" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
  </equality>
  <actuator>
    <motor name="q1" joint="q1"/>
    <motor name="q2" joint="q2"/>
    <motor name="q3" joint="q3"/>
  </actuator>
  <keyframe>
    <key name="crossing" qpos="0.02 0.01 0.3 -2.5938357158271743 1.9059677178921053 -0.47745636301875166 1.7622881978829625 1.4893086712865466 -4.387623550788939"/>
  </keyframe>
</mujoco>
