<!--
  CRANE-X7 (RT Corporation), written for lerobot-impclone from the published numbers only (no vendor files, no
  meshes): joint offsets, axes and limits from the kinematic table, link masses, centres of mass and inertias from
  the link-inertial table, servo stall torques (XM540-W270 on J2, XM430-W350 elsewhere), all in
  shared/reference/background_crane_x7_bilateral.md section 1. Zero pose = arm straight up.

  Primitive geoms serve as both collision and visual geometry (group 0). Contact bits: contype 2 = follower arm and
  tool, conaffinity 2 = scene; bit 4 = finger pads against a held handle. The scene builder turns a leader copy's
  contacts off entirely.

  Joint dynamics (not published; our estimates): armature = reflected rotor inertia J_rotor * gear^2 (XM430-W350:
  ~1e-7 kg m^2 * 353.5^2 = 0.012 kg m^2; XM540-W270: ~2e-7 kg m^2 * 272.5^2 = 0.015 kg m^2), Coulomb friction
  (frictionloss) of the gear train 0.15 Nm (XM430) / 0.25 Nm (XM540), viscous damping 0.02 Nm s/rad.
  Units: m, kg, kg m^2, rad, Nm.
-->
<mujoco model="crane_x7">
  <compiler angle="radian" autolimits="true"/>

  <option timestep="0.001" integrator="implicitfast"/>

  <default>
    <default class="crane_x7">
      <joint damping="0.02"/>
      <geom type="capsule" contype="2" conaffinity="0" group="0" rgba="0.85 0.85 0.85 1" friction="0.6 0.005 0.0001"/>
      <site group="4"/>
      <default class="xm430">
        <joint armature="0.012" frictionloss="0.15"/>
        <motor ctrlrange="-4.1 4.1"/>
      </default>
      <default class="xm540">
        <joint armature="0.015" frictionloss="0.25"/>
        <motor ctrlrange="-10.6 10.6"/>
      </default>
      <default class="finger">
        <joint axis="0 -1 0" range="0.0046 1.62601" armature="0.006" frictionloss="0.1"/>
        <geom type="box" size="0.005 0.015 0.03" contype="6" rgba="0.2 0.2 0.2 1"/>
      </default>
      <default class="dark">
        <geom rgba="0.15 0.15 0.15 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base_link" childclass="crane_x7">
      <geom name="mounting_plate" type="box" size="0.06 0.06 0.0025" pos="0 0 0.0025" class="dark"/>
      <body name="shoulder_fixed_part_link" pos="0 0 0.005">
        <inertial mass="0.388" pos="-0.00673 -0.000001 0.0179"
          fullinertia="3.25e-4 4.83e-4 5.86e-4 1.2e-9 -4.71e-5 1.95e-8"/>
        <geom name="shoulder_fixed_part" type="cylinder" size="0.034 0.018" pos="0 0 0.018"/>
        <body name="shoulder_revolute_part_link" pos="0 0 0.036">
          <inertial mass="0.253" pos="0.000243 -0.000105 0.047" diaginertia="1.79e-4 1.76e-4 8.96e-5"/>
          <joint name="j1" class="xm430" axis="0 0 1" range="-2.97132 2.97132"/>
          <geom name="shoulder_revolute_part" type="cylinder" size="0.034 0.025" pos="0 0 0.025"/>
          <body name="upper_arm_fixed_part_link" pos="0 0 0.064">
            <inertial mass="0.136" pos="0.000031 0.000019 0.0342" quat="0.7071068 0.7071068 0 0"
              diaginertia="1.68e-4 9.62e-5 1.34e-4"/>
            <joint name="j2" class="xm540" axis="0 -1 0" range="-1.5707963 1.5707963"/>
            <geom name="upper_arm_fixed_part" type="cylinder" size="0.032 0.034" quat="0.7071068 0.7071068 0 0"
              class="dark"/>
            <body name="upper_arm_revolute_part_link" pos="0 0 0.065">
              <inertial mass="0.321" pos="-0.0137 -0.000081 0.0952"
                fullinertia="1.82e-3 1.88e-3 1.59e-4 0 -3.73e-5 0"/>
              <joint name="j3" class="xm430" axis="0 0 1" range="-1.5707963 1.5707963"/>
              <geom name="upper_arm_revolute_part" size="0.033" fromto="0 0 0.02 0 0 0.16"/>
              <body name="lower_arm_fixed_part_link" pos="0 0 0.185">
                <inertial mass="0.222" pos="-0.00939 0.000064 0.0804" quat="0.7071068 0.7071068 0 0"
                  diaginertia="4.89e-4 1.14e-4 5.03e-4"/>
                <joint name="j4" class="xm430" axis="0 -1 0" range="-2.80718 0.04141"/>
                <geom name="lower_arm_fixed_part" type="cylinder" size="0.03 0.03" quat="0.7071068 0.7071068 0 0"
                  class="dark"/>
                <body name="lower_arm_revolute_part_link" pos="0 0 0.121">
                  <inertial mass="0.207" pos="-0.000084 0.000462 0.0637"
                    fullinertia="2.90e-4 2.57e-4 8.75e-5 0 0 -1.69e-5"/>
                  <joint name="j5" class="xm430" axis="0 0 1" range="-2.77343 2.77343"/>
                  <geom name="lower_arm_revolute_part" size="0.03" fromto="0 0 -0.07 0 0 0.09"/>
                  <body name="wrist_link" pos="0 0 0.129">
                    <inertial mass="0.140" pos="0.0061 0.000826 -0.00355" quat="0.7071068 0.7071068 0 0"
                      diaginertia="4.01e-5 6.13e-5 7.35e-5"/>
                    <joint name="j6" class="xm430" axis="0 -1 0" range="-1.5707963 1.5707963"/>
                    <geom name="wrist" type="box" size="0.02 0.0425 0.0175" class="dark"/>
                    <body name="gripper_base_link" pos="0 0 0.019">
                      <inertial mass="0.121" pos="0.000108 -0.00103 0.0208" diaginertia="3.20e-5 4.14e-5 4.29e-5"/>
                      <joint name="j7" class="xm430" axis="0 0 1" range="-2.96365 2.97132"/>
                      <geom name="gripper_base" type="box" size="0.03 0.025 0.021" pos="0 -0.004 0.021"/>
                      <site name="tool_center" pos="0 0 0.07"/>
                      <body name="finger_a_link" pos="-0.012 0 0.024">
                        <inertial mass="0.0158" pos="-0.00265 0.00354 0.0269" quat="0.7071068 0.7071068 0 0"
                          diaginertia="1.01e-5 4.95e-6 6.24e-6"/>
                        <joint name="gripper" class="finger"/>
                        <geom name="finger_a" class="finger" pos="0.007 0 0.03"/>
                      </body>
                      <body name="finger_b_link" pos="0.012 0 0.024">
                        <inertial mass="0.0139" pos="0.00301 0.00285 0.0309" quat="0.7071068 0.7071068 0 0"
                          diaginertia="7.48e-6 4.09e-6 4.37e-6"/>
                        <joint name="gripper_mimic" class="finger" axis="0 1 0" armature="0" frictionloss="0"/>
                        <geom name="finger_b" class="finger" pos="-0.007 0 0.03"/>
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

  <equality>
    <joint name="gripper_mimic" joint1="gripper_mimic" joint2="gripper" polycoef="0 1 0 0 0"/>
  </equality>

  <actuator>
    <motor name="j1" joint="j1" class="xm430"/>
    <motor name="j2" joint="j2" class="xm540"/>
    <motor name="j3" joint="j3" class="xm430"/>
    <motor name="j4" joint="j4" class="xm430"/>
    <motor name="j5" joint="j5" class="xm430"/>
    <motor name="j6" joint="j6" class="xm430"/>
    <motor name="j7" joint="j7" class="xm430"/>
    <motor name="gripper" joint="gripper" class="xm430"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0.1 0 -1.6 0 -1.5 0 0.3 0.3" ctrl="0 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
