<!--
  The striker world of shared/PROTOCOL_STRIKER.md: a 9 m x 6 m field, two goals, a ball, a
  planar cylinder robot and (optionally) standing robots as fixed cylinders.

  Frame: origin at the field's centre, x toward the goal the robot attacks, z up. Units: SI.

  Collision groups (contype / conaffinity bits), so only the pairs that matter are tested:
    1  the floor        touches the ball only (the robot is a planar body: no z joint, so it
                        needs no floor contact and feels no floor friction)
    2  the ball         touches the floor, the robot, the goals and the obstacles
    4  the robot        touches the ball, the goals and the obstacles
    8  goals/obstacles  touch the ball and the robot (never each other: all are static)

  The obstacles (bodies obstacle0 .. obstacle4) are mocap bodies placed per situation by the
  world, which compiles this file without the ones a situation does not use (they would wait
  far outside the field, at the positions below, and only cost time).
-->
<mujoco model="striker">
  <!-- 5 ms physics step (the protocol allows at most 5 ms). Semi-implicit Euler: the velocity
       servos' feedback is explicit, kv dt / m = 80 x 0.005 / 5 = 0.08 per step forward and
       0.9 x 0.005 / 0.05625 = 0.08 yaw, far inside Euler's stable range (< 2), and it skips the
       implicit integrators' extra factorization per step (implicitfast: 0.150 s to 90 %, Euler:
       0.140 s; both within the protocol's 0.2 s). -->
  <option timestep="0.005" integrator="Euler" cone="pyramidal">
    <!-- midphase (a bounding-volume tree per body) pays off for bodies of many geoms; here every
         body has one, and without it the same trajectories come out bit for bit, 8 % sooner
         (measured on 6 teacher episodes replayed both ways).
         sleep: a tree at rest (velocity below sleep_tolerance, 1 mm/s, for 10 steps) is not
         integrated or collided until something touches it. Only the ball can sleep: the compiler
         gives the robot's actuated tree the policy "never" (model.tree_sleep_policy). A resting
         ball then costs nothing, and the awake robot's touch wakes it (both checked in
         tests/core/worlds/test_striker_world.py); a rolling ball is frozen once slower than
         1 mm/s, where it would have stopped within a fraction of a millimetre anyway. -->
    <flag energy="disable" midphase="disable" sleep="enable"/>
  </option>

  <default>
    <geom solref="0.005 1" solimp="0.95 0.99 0.001"/>
    <default class="static">
      <geom contype="8" conaffinity="6" rgba="0.9 0.9 0.9 1"/>
    </default>
  </default>

  <worldbody>
    <!-- The floor: a plane, no walls around the field (a ball that leaves it is out). -->
    <geom name="floor" type="plane" size="6 4.5 0.1" contype="1" conaffinity="2" friction="0.5 0.005 0.0013"
          rgba="0.2 0.55 0.2 1"/>

    <!-- The goal attacked: mouth on x = 4.5 between posts at y = +-0.75 (radius 0.05), 0.5 m deep,
         back and side walls so a ball inside stays inside. -->
    <geom name="goal_post_left" class="static" type="cylinder" size="0.05 0.25" pos="4.5 0.75 0.25"/>
    <geom name="goal_post_right" class="static" type="cylinder" size="0.05 0.25" pos="4.5 -0.75 0.25"/>
    <geom name="goal_back" class="static" type="box" size="0.02 0.77 0.25" pos="5.02 0 0.25"/>
    <geom name="goal_side_left" class="static" type="box" size="0.25 0.02 0.25" pos="4.75 0.77 0.25"/>
    <geom name="goal_side_right" class="static" type="box" size="0.25 0.02 0.25" pos="4.75 -0.77 0.25"/>

    <!-- The own goal, mirrored at x = -4.5. -->
    <geom name="own_post_left" class="static" type="cylinder" size="0.05 0.25" pos="-4.5 0.75 0.25"/>
    <geom name="own_post_right" class="static" type="cylinder" size="0.05 0.25" pos="-4.5 -0.75 0.25"/>
    <geom name="own_back" class="static" type="box" size="0.02 0.77 0.25" pos="-5.02 0 0.25"/>
    <geom name="own_side_left" class="static" type="box" size="0.25 0.02 0.25" pos="-4.75 0.77 0.25"/>
    <geom name="own_side_right" class="static" type="box" size="0.25 0.02 0.25" pos="-4.75 -0.77 0.25"/>

    <!-- Standing robots of experiment 6: cylinders r 0.15 fixed to the floor. Mocap bodies, so the
         world places them per situation (data.mocap_pos) without recompiling; unused ones wait
         far outside the field. -->
    <body name="obstacle0" mocap="true" pos="100 0 0.15">
      <geom name="obstacle0" class="static" type="cylinder" size="0.15 0.15" rgba="0.2 0.2 0.8 1"/>
    </body>
    <body name="obstacle1" mocap="true" pos="101 0 0.15">
      <geom name="obstacle1" class="static" type="cylinder" size="0.15 0.15" rgba="0.2 0.2 0.8 1"/>
    </body>
    <body name="obstacle2" mocap="true" pos="102 0 0.15">
      <geom name="obstacle2" class="static" type="cylinder" size="0.15 0.15" rgba="0.2 0.2 0.8 1"/>
    </body>
    <body name="obstacle3" mocap="true" pos="103 0 0.15">
      <geom name="obstacle3" class="static" type="cylinder" size="0.15 0.15" rgba="0.2 0.2 0.8 1"/>
    </body>
    <body name="obstacle4" mocap="true" pos="104 0 0.15">
      <geom name="obstacle4" class="static" type="cylinder" size="0.15 0.15" rgba="0.2 0.2 0.8 1"/>
    </body>

    <!-- The ball: r 0.05, 0.045 kg. condim 6 adds torsional and rolling friction; the rolling
         coefficient 0.0013 (with the floor's, MuJoCo takes the larger) makes a ball rolling at
         1.0 m/s stop after ~3 m (measured in tests/core/worlds/striker). -->
    <body name="ball" pos="0 0 0.05">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="0.05" mass="0.045" condim="6" friction="0.5 0.005 0.0013"
            contype="2" conaffinity="15" rgba="1 0.5 0 1"/>
    </body>

    <!-- The robot: a cylinder r 0.15, h 0.3, 5 kg, planar (slide x, slide y, hinge z). -->
    <body name="robot" pos="0 0 0.151">
      <joint name="robot_x" type="slide" axis="1 0 0"/>
      <joint name="robot_y" type="slide" axis="0 1 0"/>
      <joint name="robot_yaw" type="hinge" axis="0 0 1"/>
      <geom name="robot" type="cylinder" size="0.15 0.15" mass="5" contype="4" conaffinity="10" friction="0.3 0.005 0.0001"
            rgba="0.8 0.1 0.1 1"/>
      <!-- The actuators act in this site's frame: x forward along the heading, y to the left. -->
      <site name="base_link" pos="0 0 0" size="0.02"/>
    </body>
  </worldbody>

  <actuator>
    <!-- Velocity servos in base_link: force = kv (command - velocity). kv / mass = 16 /s, so a step
         command reaches 90 % after ln(10)/16 = 0.144 s forward (protocol: within 0.2 s); the
         lateral servo holds the sideways speed at 0 (a wheeled robot does not slip sideways). -->
    <velocity name="forward" site="base_link" gear="1 0 0 0 0 0" kv="80" forcerange="-200 200"/>
    <velocity name="lateral" site="base_link" gear="0 1 0 0 0 0" kv="80" forcerange="-200 200"/>
    <!-- yaw: the cylinder's inertia about z is 0.5 m r^2 = 0.05625 kg m^2; kv 0.9 gives 16 /s too. -->
    <velocity name="yaw" site="base_link" gear="0 0 0 0 0 1" kv="0.9" forcerange="-20 20"/>
  </actuator>
</mujoco>
