<!-- The 6-UPS Gough-Stewart platform of optsing_problems.gough_stewart as MJCF: the platform
     a free body; per leg a cylinder on a U joint (two hinges) carrying the piston rod on the
     actuated slide, its end closed onto the platform by a connect equality (the S joint).
     The keyframe "home" is the configuration at (0, 0, 0.5, 0, 0, 1.2), whose yaw line to
     1.9 rad crosses the Type-2 locus at yaw = pi/2. Read with mechanism: {mjcf: ...,
     platform: P, actuated: [q1, ..., q6], coordinates: [x, y, z, roll, pitch, yaw]}. -->
<mujoco model="gough_stewart">
  <compiler angle="radian"/>
  <option timestep="1e-4" integrator="RK4" gravity="0.0 0.0 -9.81">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="platform">
      <freejoint name="platform"/>
      <inertial pos="0 0 0" mass="10.0" diaginertia="0.25 0.25 0.45"/>
      <site name="P"/>
      <site name="b1" pos="0.1928362829059618 -0.2298133329356934 0.0"/>
      <site name="b2" pos="0.1928362829059618 0.2298133329356934 0.0"/>
      <site name="b3" pos="0.10260604299770064 0.2819077862357725 0.0"/>
      <site name="b4" pos="-0.2954423259036624 0.05209445330007908 0.0"/>
      <site name="b5" pos="-0.2954423259036624 -0.05209445330007914 0.0"/>
      <site name="b6" pos="0.1026060429977007 -0.2819077862357725 0.0"/>
    </body>
    <body name="cylinder1" pos="0.492403876506104 -0.08682408883346517 0.0">
      <joint name="u1x" type="hinge" axis="1 0 0"/>
      <joint name="u1y" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0.15" mass="2.0" diaginertia="0.02 0.02 1e-09"/>
      <body name="rod1">
        <joint name="q1" type="slide" axis="0 0 1"/>
        <inertial pos="0 0 -0.15" mass="1.0" diaginertia="0.01 0.01 1e-09"/>
        <site name="rod_end1"/>
      </body>
    </body>
    <body name="cylinder2" pos="0.492403876506104 0.08682408883346517 0.0">
      <joint name="u2x" type="hinge" axis="1 0 0"/>
      <joint name="u2y" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0.15" mass="2.0" diaginertia="0.02 0.02 1e-09"/>
      <body name="rod2">
        <joint name="q2" type="slide" axis="0 0 1"/>
        <inertial pos="0 0 -0.15" mass="1.0" diaginertia="0.01 0.01 1e-09"/>
        <site name="rod_end2"/>
      </body>
    </body>
    <body name="cylinder3" pos="-0.17101007166283436 0.4698463103929542 0.0">
      <joint name="u3x" type="hinge" axis="1 0 0"/>
      <joint name="u3y" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0.15" mass="2.0" diaginertia="0.02 0.02 1e-09"/>
      <body name="rod3">
        <joint name="q3" type="slide" axis="0 0 1"/>
        <inertial pos="0 0 -0.15" mass="1.0" diaginertia="0.01 0.01 1e-09"/>
        <site name="rod_end3"/>
      </body>
    </body>
    <body name="cylinder4" pos="-0.3213938048432697 0.383022221559489 0.0">
      <joint name="u4x" type="hinge" axis="1 0 0"/>
      <joint name="u4y" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0.15" mass="2.0" diaginertia="0.02 0.02 1e-09"/>
      <body name="rod4">
        <joint name="q4" type="slide" axis="0 0 1"/>
        <inertial pos="0 0 -0.15" mass="1.0" diaginertia="0.01 0.01 1e-09"/>
        <site name="rod_end4"/>
      </body>
    </body>
    <body name="cylinder5" pos="-0.32139380484326974 -0.38302222155948895 0.0">
      <joint name="u5x" type="hinge" axis="1 0 0"/>
      <joint name="u5y" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0.15" mass="2.0" diaginertia="0.02 0.02 1e-09"/>
      <body name="rod5">
        <joint name="q5" type="slide" axis="0 0 1"/>
        <inertial pos="0 0 -0.15" mass="1.0" diaginertia="0.01 0.01 1e-09"/>
        <site name="rod_end5"/>
      </body>
    </body>
    <body name="cylinder6" pos="-0.17101007166283427 -0.4698463103929542 0.0">
      <joint name="u6x" type="hinge" axis="1 0 0"/>
      <joint name="u6y" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0.15" mass="2.0" diaginertia="0.02 0.02 1e-09"/>
      <body name="rod6">
        <joint name="q6" type="slide" axis="0 0 1"/>
        <inertial pos="0 0 -0.15" mass="1.0" diaginertia="0.01 0.01 1e-09"/>
        <site name="rod_end6"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect site1="b1" site2="rod_end1" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
    <connect site1="b2" site2="rod_end2" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
    <connect site1="b3" site2="rod_end3" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
    <connect site1="b4" site2="rod_end4" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
    <connect site1="b5" site2="rod_end5" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
    <connect site1="b6" site2="rod_end6" solref="0.0002 1" solimp="0.9999 0.9999 0.001"/>
  </equality>
  <actuator>
    <motor name="q1" joint="q1"/>
    <motor name="q2" joint="q2"/>
    <motor name="q3" joint="q3"/>
    <motor name="q4" joint="q4"/>
    <motor name="q5" joint="q5"/>
    <motor name="q6" joint="q6"/>
  </actuator>
  <keyframe>
    <key name="home" qpos="0.0 0.0 0.5 0.8253356149096783 0.0 0.0 0.5646424733950353 -0.3513514677560226 -0.37290719761852886 0.5718342450987278 -0.338778401866615 -0.8764944426747054 0.8285265895489488 0.49832068892983405 -0.09555570693111895 0.5718342450987278 0.907221103953289 0.2014547482652107 0.8285265895489486 -0.17573160821375375 0.47769644996593313 0.5718342450987278 -0.7473481619227892 0.6045667910301519 0.8285265895489486"/>
  </keyframe>
</mujoco>
