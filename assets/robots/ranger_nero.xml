<!--
  SAKI robot: an omnidirectional Ranger Mini V3-like base carrying a torso with two Nero-like 7-DOF
  arms, parallel-jaw grippers and a head stereo camera. Authored in this project from primitive
  shapes; docs/robot.md lists every dimension and where it comes from.

  This file is the single description of the robot: robot::Model derives kinematics and limits from
  the compiled model, and the simulator steps the same model. Worlds include it
  (<include file="../robots/ranger_nero.xml"/>). The <custom> section names the parts SAKI needs
  (base joints, arms, TCPs, cameras) and carries the velocity and acceleration limits, which MJCF has
  no attribute for.

  Frames:
    base      x forward, y left, z up; origin on the ground under the base centre.
    *_tcp     between the finger pads; z is the approach direction (out of the palm), the fingers
              close along y.
    head_*    MuJoCo cameras look along -z with y up; SAKI's API converts to OpenCV (x right, y down,
              z forward). head_right sits 0.12 m to the right (image +x) of head_left.
-->
<mujoco model="ranger_nero">
  <compiler angle="radian" autolimits="true"/>
  <!-- Grasping needs elliptic cones, a high impratio and a 2 ms step (docs/robot.md). -->
  <option timestep="0.002" cone="elliptic" impratio="10" integrator="Euler"/>
  <size njmax="1200" nconmax="300"/>
  <visual>
    <global offwidth="1280" offheight="960"/>
    <quality shadowsize="2048"/>
  </visual>

  <default>
    <default class="robot">
      <default class="robot_link">
        <geom contype="1" conaffinity="1" condim="3" friction="0.8 0.02 0.001" group="0"/>
      </default>
      <default class="robot_visual">
        <geom contype="0" conaffinity="0" group="1"/>
      </default>
      <default class="arm_joint">
        <joint type="hinge" limited="true" armature="0.05" damping="0.5"/>
      </default>
      <default class="finger_joint">
        <joint type="slide" limited="true" range="0 0.05" armature="0.01" damping="8"/>
      </default>
      <default class="finger_pad">
        <geom type="box" size="0.02 0.006 0.035" mass="0.05" contype="1" conaffinity="1"
              condim="6" friction="1.5 0.05 0.002" solref="0.004 1" solimp="0.95 0.99 0.001"
              rgba="0.1 0.1 0.1 1"/>
      </default>
      <default class="base_joint">
        <joint limited="false" armature="1" damping="20"/>
      </default>
      <default class="arm_motor">
        <motor gear="1" ctrllimited="true" ctrlrange="-80 80"/>
      </default>
      <default class="base_motor">
        <motor gear="1" ctrllimited="true" ctrlrange="-3000 3000"/>
      </default>
      <default class="finger_servo">
        <position kp="1500" ctrllimited="true" ctrlrange="0 0.05" forcelimited="true"
                  forcerange="-40 40"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base" pos="0 0 0" childclass="robot">
      <joint name="base_x" class="base_joint" type="slide" axis="1 0 0"/>
      <joint name="base_y" class="base_joint" type="slide" axis="0 1 0"/>
      <joint name="base_yaw" class="base_joint" type="hinge" axis="0 0 1"/>
      <!-- Chassis 0.74 x 0.50 m, top at 0.34 m; clear of the floor (the planar joints carry it). -->
      <geom name="chassis" class="robot_link" type="box" size="0.37 0.25 0.13" pos="0 0 0.21"
            mass="60" rgba="0.18 0.2 0.24 1"/>
      <geom class="robot_visual" type="box" size="0.36 0.24 0.005" pos="0 0 0.345" rgba="0.9 0.5 0.1 1"/>
      <geom class="robot_visual" type="cylinder" size="0.09 0.035" pos="0.245 0.19 0.09" euler="1.5708 0 0" rgba="0.05 0.05 0.05 1"/>
      <geom class="robot_visual" type="cylinder" size="0.09 0.035" pos="0.245 -0.19 0.09" euler="1.5708 0 0" rgba="0.05 0.05 0.05 1"/>
      <geom class="robot_visual" type="cylinder" size="0.09 0.035" pos="-0.245 0.19 0.09" euler="1.5708 0 0" rgba="0.05 0.05 0.05 1"/>
      <geom class="robot_visual" type="cylinder" size="0.09 0.035" pos="-0.245 -0.19 0.09" euler="1.5708 0 0" rgba="0.05 0.05 0.05 1"/>
      <site name="base_center" pos="0 0 0.34" size="0.01" group="4"/>
      <body name="torso" pos="0 0 0">
        <!-- Column 0.18 x 0.18 m from the chassis top to 1.22 m. -->
        <geom name="torso" class="robot_link" type="box" size="0.09 0.09 0.44" pos="0.12 0 0.78"
              mass="12" rgba="0.75 0.75 0.78 1"/>
        <body name="head" pos="0.14 0 1.48">
          <geom class="robot_link" type="box" size="0.04 0.1 0.03" mass="0.5" rgba="0.1 0.1 0.12 1"/>
          <geom class="robot_visual" type="cylinder" size="0.02 0.1" pos="-0.02 0 -0.12" rgba="0.5 0.5 0.5 1"/>
          <!-- Stereo pair: 0.12 m baseline, 60 deg vertical field of view, looking 45 deg down. -->
          <camera name="head_left" pos="0.045 0.06 0" xyaxes="0 -1 0 0.70710678 0 0.70710678" fovy="60"/>
          <camera name="head_right" pos="0.045 -0.06 0" xyaxes="0 -1 0 0.70710678 0 0.70710678" fovy="60"/>
          <site name="head_camera_center" pos="0.045 0 0" size="0.01" group="4"/>
        </body>

      <!-- left arm: Nero-like 7-DOF chain on the torso front, mount normal forward and 20 deg down -->
      <body name="left_arm_mount" pos="0.21 0.18 1.12" xyaxes="0 1 0 0.34202014 0 0.93969262">
        <geom class="robot_link" type="cylinder" size="0.05 0.045" pos="0 0 0.045" mass="0.77" rgba="0.25 0.25 0.28 1"/>
        <body name="left_link1" pos="0 0 0.138">
          <joint name="left_j1" class="arm_joint" axis="0 0 1" range="-2.7 2.7"/>
          <geom class="robot_link" type="sphere" size="0.055" mass="0.77" rgba="0.85 0.85 0.88 1"/>
          <body name="left_link2">
            <joint name="left_j2" class="arm_joint" axis="1 0 0" range="-1.74 1.74"/>
            <geom class="robot_link" type="capsule" fromto="0 0 0.07 0 0 0.21" size="0.045" mass="0.49" rgba="0.85 0.85 0.88 1"/>
            <body name="left_link3" pos="0 0 0.31">
              <joint name="left_j3" class="arm_joint" axis="0 0 1" range="-2.75 2.75"/>
              <geom class="robot_link" type="sphere" size="0.048" mass="0.67" rgba="0.25 0.25 0.28 1"/>
              <body name="left_link4">
                <joint name="left_j4" class="arm_joint" axis="-1 0 0" range="-1.01 2.14"/>
                <geom class="robot_link" type="capsule" fromto="0 0 0.1 0 0 0.215" size="0.04" mass="0.41" rgba="0.85 0.85 0.88 1"/>
                <body name="left_link5" pos="0 0 0.27">
                  <joint name="left_j5" class="arm_joint" axis="0 0 1" range="-2.75 2.75"/>
                  <geom class="robot_link" type="sphere" size="0.04" mass="0.56" rgba="0.25 0.25 0.28 1"/>
                  <body name="left_link6">
                    <joint name="left_j6" class="arm_joint" axis="1 0 0" range="-0.73 0.95"/>
                    <geom class="robot_visual" type="cylinder" size="0.03 0.012" pos="0 0 0.012" mass="0.31" rgba="0.85 0.85 0.88 1"/>
                    <body name="left_link7" pos="0 0 0.0235">
                      <joint name="left_j7" class="arm_joint" axis="0 0 1" range="-1.57 1.57"/>
                      <!-- gripper, turned so that the fingers close horizontally at j7 = 0: palm, two
                           sliding fingers with box pads, the TCP between the pads -->
                      <body name="left_gripper" euler="0 0 1.5707963267948966">
                        <geom class="robot_link" type="box" size="0.035 0.06 0.025" pos="0 0 0.035" mass="0.35" rgba="0.2 0.2 0.22 1"/>
                        <site name="left_flange" pos="0 0 0.01" size="0.01" rgba="1 0.6 0 1" group="4"/>
                        <body name="left_finger_a" pos="0 0 0.06">
                          <joint name="left_finger_a" class="finger_joint" axis="0 1 0"/>
                          <geom class="finger_pad" pos="0 0.006 0.035"/>
                        </body>
                        <body name="left_finger_b" pos="0 0 0.06">
                          <joint name="left_finger_b" class="finger_joint" axis="0 -1 0"/>
                          <geom class="finger_pad" pos="0 -0.006 0.035"/>
                        </body>
                        <site name="left_tcp" pos="0 0 0.095" size="0.008" rgba="1 0 0 1" group="4"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- right arm: Nero-like 7-DOF chain on the torso front, mount normal forward and 20 deg down -->
      <body name="right_arm_mount" pos="0.21 -0.18 1.12" xyaxes="0 1 0 0.34202014 0 0.93969262">
        <geom class="robot_link" type="cylinder" size="0.05 0.045" pos="0 0 0.045" mass="0.77" rgba="0.25 0.25 0.28 1"/>
        <body name="right_link1" pos="0 0 0.138">
          <joint name="right_j1" class="arm_joint" axis="0 0 1" range="-2.7 2.7"/>
          <geom class="robot_link" type="sphere" size="0.055" mass="0.77" rgba="0.85 0.85 0.88 1"/>
          <body name="right_link2">
            <joint name="right_j2" class="arm_joint" axis="1 0 0" range="-1.74 1.74"/>
            <geom class="robot_link" type="capsule" fromto="0 0 0.07 0 0 0.21" size="0.045" mass="0.49" rgba="0.85 0.85 0.88 1"/>
            <body name="right_link3" pos="0 0 0.31">
              <joint name="right_j3" class="arm_joint" axis="0 0 1" range="-2.75 2.75"/>
              <geom class="robot_link" type="sphere" size="0.048" mass="0.67" rgba="0.25 0.25 0.28 1"/>
              <body name="right_link4">
                <joint name="right_j4" class="arm_joint" axis="-1 0 0" range="-1.01 2.14"/>
                <geom class="robot_link" type="capsule" fromto="0 0 0.1 0 0 0.215" size="0.04" mass="0.41" rgba="0.85 0.85 0.88 1"/>
                <body name="right_link5" pos="0 0 0.27">
                  <joint name="right_j5" class="arm_joint" axis="0 0 1" range="-2.75 2.75"/>
                  <geom class="robot_link" type="sphere" size="0.04" mass="0.56" rgba="0.25 0.25 0.28 1"/>
                  <body name="right_link6">
                    <joint name="right_j6" class="arm_joint" axis="1 0 0" range="-0.73 0.95"/>
                    <geom class="robot_visual" type="cylinder" size="0.03 0.012" pos="0 0 0.012" mass="0.31" rgba="0.85 0.85 0.88 1"/>
                    <body name="right_link7" pos="0 0 0.0235">
                      <joint name="right_j7" class="arm_joint" axis="0 0 1" range="-1.57 1.57"/>
                      <!-- gripper, turned so that the fingers close horizontally at j7 = 0: palm, two
                           sliding fingers with box pads, the TCP between the pads -->
                      <body name="right_gripper" euler="0 0 1.5707963267948966">
                        <geom class="robot_link" type="box" size="0.035 0.06 0.025" pos="0 0 0.035" mass="0.35" rgba="0.2 0.2 0.22 1"/>
                        <site name="right_flange" pos="0 0 0.01" size="0.01" rgba="1 0.6 0 1" group="4"/>
                        <body name="right_finger_a" pos="0 0 0.06">
                          <joint name="right_finger_a" class="finger_joint" axis="0 1 0"/>
                          <geom class="finger_pad" pos="0 0.006 0.035"/>
                        </body>
                        <body name="right_finger_b" pos="0 0 0.06">
                          <joint name="right_finger_b" class="finger_joint" axis="0 -1 0"/>
                          <geom class="finger_pad" pos="0 -0.006 0.035"/>
                        </body>
                        <site name="right_tcp" pos="0 0 0.095" size="0.008" rgba="1 0 0 1" group="4"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="torso" body2="left_link2"/>
    <exclude body1="torso" body2="right_link2"/>
    <!-- The shoulder's second link against its own mount: the primitive shapes overlap at large
         j2 where the real joint's housing does not (found by the S4 runs: the arm could not
         settle with link2 pressed on the mount). -->
    <exclude body1="left_arm_mount" body2="left_link2"/>
    <exclude body1="right_arm_mount" body2="right_link2"/>
    <exclude body1="left_link3" body2="left_link5"/>
    <exclude body1="right_link3" body2="right_link5"/>
    <exclude body1="left_link5" body2="left_link7"/>
    <exclude body1="right_link5" body2="right_link7"/>
    <exclude body1="left_link4" body2="left_link7"/>
    <exclude body1="right_link4" body2="right_link7"/>
    <exclude body1="left_link5" body2="left_gripper"/>
    <exclude body1="right_link5" body2="right_gripper"/>
    <exclude body1="left_link4" body2="left_gripper"/>
    <exclude body1="right_link4" body2="right_gripper"/>
  </contact>

  <equality>
    <!-- Each gripper's fingers are mechanically coupled (one drive, a rack and pinion): the pads
         move symmetrically, so a load along the closing axis cannot push the held object sideways.
         This is the gripper's mechanism, not a grasp-attachment aid. -->
    <joint name="left_finger_coupling" joint1="left_finger_a" joint2="left_finger_b" polycoef="0 1 0 0 0"
           solref="0.005 1"/>
    <joint name="right_finger_coupling" joint1="right_finger_a" joint2="right_finger_b" polycoef="0 1 0 0 0"
           solref="0.005 1"/>
  </equality>

  <actuator>
    <motor name="base_x" joint="base_x" class="base_motor"/>
    <motor name="base_y" joint="base_y" class="base_motor"/>
    <motor name="base_yaw" joint="base_yaw" class="base_motor"/>
    <motor name="left_j1" joint="left_j1" class="arm_motor"/>
    <motor name="left_j2" joint="left_j2" class="arm_motor"/>
    <motor name="left_j3" joint="left_j3" class="arm_motor"/>
    <motor name="left_j4" joint="left_j4" class="arm_motor"/>
    <motor name="left_j5" joint="left_j5" class="arm_motor"/>
    <motor name="left_j6" joint="left_j6" class="arm_motor"/>
    <motor name="left_j7" joint="left_j7" class="arm_motor"/>
    <position name="left_finger_a" joint="left_finger_a" class="finger_servo"/>
    <position name="left_finger_b" joint="left_finger_b" class="finger_servo"/>
    <motor name="right_j1" joint="right_j1" class="arm_motor"/>
    <motor name="right_j2" joint="right_j2" class="arm_motor"/>
    <motor name="right_j3" joint="right_j3" class="arm_motor"/>
    <motor name="right_j4" joint="right_j4" class="arm_motor"/>
    <motor name="right_j5" joint="right_j5" class="arm_motor"/>
    <motor name="right_j6" joint="right_j6" class="arm_motor"/>
    <motor name="right_j7" joint="right_j7" class="arm_motor"/>
    <position name="right_finger_a" joint="right_finger_a" class="finger_servo"/>
    <position name="right_finger_b" joint="right_finger_b" class="finger_servo"/>
  </actuator>

  <custom>
    <!-- What SAKI reads (robot::Model): the whole-body configuration is
         (base_x, base_y, base_yaw, left j1..j7, right j1..j7). -->
    <text name="saki:base:joints" data="base_x base_y base_yaw"/>
    <numeric name="saki:base:max_velocity" data="1.0 1.0 1.5"/>
    <numeric name="saki:base:max_acceleration" data="1.0 1.0 2.0"/>
    <text name="saki:arms" data="left right"/>
    <text name="saki:arm:left:joints" data="left_j1 left_j2 left_j3 left_j4 left_j5 left_j6 left_j7"/>
    <text name="saki:arm:left:tcp" data="left_tcp"/>
    <text name="saki:arm:left:fingers" data="left_finger_a left_finger_b"/>
    <numeric name="saki:arm:left:max_velocity" data="2.0 2.0 2.0 2.0 2.6 2.6 2.6"/>
    <numeric name="saki:arm:left:max_acceleration" data="6 6 6 6 8 8 8"/>
    <numeric name="saki:arm:left:home" data="0.25 1.2 0 2.0 0 0.9 0"/>
    <numeric name="saki:arm:left:stow" data="0 1.55 0 0.65 0 0.8 1.57"/>
    <text name="saki:arm:right:joints" data="right_j1 right_j2 right_j3 right_j4 right_j5 right_j6 right_j7"/>
    <text name="saki:arm:right:tcp" data="right_tcp"/>
    <text name="saki:arm:right:fingers" data="right_finger_a right_finger_b"/>
    <numeric name="saki:arm:right:max_velocity" data="2.0 2.0 2.0 2.0 2.6 2.6 2.6"/>
    <numeric name="saki:arm:right:max_acceleration" data="6 6 6 6 8 8 8"/>
    <numeric name="saki:arm:right:home" data="-0.25 1.2 0 2.0 0 0.9 0"/>
    <numeric name="saki:arm:right:stow" data="0 1.55 0 0.65 0 0.8 1.57"/>
    <text name="saki:cameras" data="head_left head_right"/>
    <numeric name="saki:camera:head_left:resolution" data="640 480"/>
    <numeric name="saki:camera:head_right:resolution" data="640 480"/>
    <text name="saki:stereo" data="head_left head_right"/>
  </custom>
</mujoco>
