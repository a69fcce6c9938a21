<mujoco model="vta_home">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic"/>
  <visual><global offwidth="1280" offheight="720"/></visual>
  <default>
    <geom contype="0" conaffinity="0" condim="3" friction="1 0.01 0.001" solref="0.01 1"/>
    <default class="robot">
      <geom group="3" density="300"/>
      <joint damping="2" armature="0.05"/>
    </default>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.8 0.75 0.7" rgb2="0.75 0.7 0.65" width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="10 8"/>
  </asset>
  <worldbody>
    <light pos="5 4 6" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" pos="5 4 0" size="5.5 4.5 0.1" material="floor" contype="1" conaffinity="0"/>
    <geom name="wall0" type="box" pos="5 0 0.6" size="5.05 0.05 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <geom name="wall1" type="box" pos="5 8 0.6" size="5.05 0.05 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <geom name="wall2" type="box" pos="0 4 0.6" size="0.05 4.05 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <geom name="wall3" type="box" pos="10 4 0.6" size="0.05 4.05 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <geom name="wall4" type="box" pos="0.7 4.5 0.6" size="0.75 0.05 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <geom name="wall5" type="box" pos="4.1 4.5 0.6" size="1.55 0.05 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <geom name="wall6" type="box" pos="8.5 4.5 0.6" size="1.55 0.05 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <geom name="wall7" type="box" pos="0.7 3 0.6" size="0.75 0.05 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <geom name="wall8" type="box" pos="3.5 3 0.6" size="0.95 0.05 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <geom name="wall9" type="box" pos="6.4 3 0.6" size="0.85 0.05 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <geom name="wall10" type="box" pos="9.2 3 0.6" size="0.85 0.05 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <geom name="wall11" type="box" pos="4 4.7 0.6" size="0.05 0.25 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <geom name="wall12" type="box" pos="4 7.05 0.6" size="0.05 1 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <geom name="wall13" type="box" pos="4 1.5 0.6" size="0.05 1.55 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <geom name="wall14" type="box" pos="6 1.5 0.6" size="0.05 1.55 0.6" rgba="0.92 0.9 0.85 1" contype="1" conaffinity="4"/>
    <body name="kitchen_counter" pos="0.36 6.6 0">
      <geom name="kitchen_counter" type="box" pos="0 0 0.45" size="0.3 1.2 0.45" rgba="0.85 0.85 0.8 1" contype="1" conaffinity="4"/>
    </body>
    <body name="kitchen_table" pos="2.4 6.4 0">
      <geom name="kitchen_table" type="box" pos="0 0 0.375" size="0.45 0.35 0.375" rgba="0.55 0.38 0.22 1" contype="1" conaffinity="4"/>
    </body>
    <body name="sofa" pos="8.4 7.5 0">
      <geom name="sofa" type="box" pos="0 0 0.225" size="1 0.4 0.225" rgba="0.3 0.35 0.6 1" contype="1" conaffinity="4"/>
      <geom name="sofa_0" type="box" pos="0 0.3 0.75" size="1 0.1 0.3" rgba="0.3 0.35 0.6 1" contype="1" conaffinity="4"/>
    </body>
    <body name="coffee_table" pos="8.4 6.3 0">
      <geom name="coffee_table" type="box" pos="0 0 0.225" size="0.5 0.3 0.225" rgba="0.55 0.38 0.22 1" contype="1" conaffinity="4"/>
    </body>
    <body name="shelf" pos="4.26 7.3 0">
      <geom name="shelf" type="box" pos="0 0 0.5" size="0.2 0.5 0.5" rgba="0.45 0.3 0.2 1" contype="1" conaffinity="4"/>
    </body>
    <body name="bed" pos="1.05 1 0">
      <geom name="bed" type="box" pos="0 0 0.25" size="1 0.8 0.25" rgba="0.8 0.8 0.9 1" contype="1" conaffinity="4"/>
    </body>
    <body name="desk" pos="8.4 0.41 0">
      <geom name="desk" type="box" pos="0 0 0.375" size="0.7 0.35 0.375" rgba="0.55 0.38 0.22 1" contype="1" conaffinity="4"/>
    </body>
    <body name="red_cup" pos="2.25 6.12 0.802">
      <freejoint name="red_cup"/>
      <geom name="red_cup" type="cylinder" size="0.035 0.05" rgba="0.85 0.1 0.1 1" mass="0.12" contype="2" conaffinity="3" friction="1.2 0.02 0.002" condim="4"/>
    </body>
    <body name="blue_cup" pos="2.6 6.12 0.802">
      <freejoint name="blue_cup"/>
      <geom name="blue_cup" type="cylinder" size="0.035 0.05" rgba="0.1 0.2 0.85 1" mass="0.12" contype="2" conaffinity="3" friction="1.2 0.02 0.002" condim="4"/>
    </body>
    <body name="glass" pos="0.55 6.9 0.957">
      <freejoint name="glass"/>
      <geom name="glass" type="cylinder" size="0.03 0.055" rgba="0.8 0.9 0.95 0.5" mass="0.1" contype="2" conaffinity="3" friction="1.2 0.02 0.002" condim="4"/>
    </body>
    <body name="water_bottle" pos="0.55 6.2 1.012">
      <freejoint name="water_bottle"/>
      <geom name="water_bottle" type="cylinder" size="0.035 0.11" rgba="0.6 0.8 1 0.7" mass="0.3" contype="2" conaffinity="3" friction="1.2 0.02 0.002" condim="4"/>
    </body>
    <body name="blue_book" pos="4.38 7.1 1.017">
      <freejoint name="blue_book"/>
      <geom name="blue_book" type="box" size="0.07 0.05 0.015" rgba="0.1 0.25 0.8 1" mass="0.25" contype="2" conaffinity="3" friction="1.2 0.02 0.002" condim="4"/>
    </body>
    <body name="red_book" pos="8.1 0.65 0.767">
      <freejoint name="red_book"/>
      <geom name="red_book" type="box" size="0.07 0.05 0.015" rgba="0.8 0.15 0.1 1" mass="0.25" contype="2" conaffinity="3" friction="1.2 0.02 0.002" condim="4"/>
    </body>
    <body name="apple" pos="8.2 6.1 0.492">
      <freejoint name="apple"/>
      <geom name="apple" type="sphere" size="0.04" rgba="0.8 0.05 0.05 1" mass="0.15" contype="2" conaffinity="3" friction="1.2 0.02 0.002" condim="4"/>
    </body>
    <body name="phone" pos="8.65 6.1 0.46">
      <freejoint name="phone"/>
      <geom name="phone" type="box" size="0.04 0.075 0.008" rgba="0.1 0.1 0.1 1" mass="0.15" contype="2" conaffinity="3" friction="1.2 0.02 0.002" condim="4"/>
    </body>
    <body name="keys" pos="8.7 0.65 0.762">
      <freejoint name="keys"/>
      <geom name="keys" type="box" size="0.04 0.025 0.01" rgba="0.75 0.7 0.3 1" mass="0.05" contype="2" conaffinity="3" friction="1.2 0.02 0.002" condim="4"/>
    </body>
    <body name="green_ball" pos="1.6 1.6 0.552">
      <freejoint name="green_ball"/>
      <geom name="green_ball" type="sphere" size="0.05" rgba="0.1 0.75 0.2 1" mass="0.1" contype="2" conaffinity="3" friction="1.2 0.02 0.002" condim="4"/>
    </body>

    <body name="user" mocap="true" pos="7 6.6 0" quat="0.7071 0 0 -0.7071">
      <geom name="user_body" type="capsule" fromto="0 0 0.15 0 0 1.35" size="0.17" rgba="0.9 0.6 0.4 1" group="2"
            contype="0" conaffinity="0"/>
      <geom name="user_head" type="sphere" pos="0 0 1.6" size="0.11" rgba="0.95 0.75 0.6 1" group="2"
            contype="0" conaffinity="0"/>
      <geom name="user_arm" type="capsule" fromto="0 -0.2 1.35 0.3 -0.22 1.0" size="0.04" rgba="0.9 0.6 0.4 1"
            group="2" contype="0" conaffinity="0"/>
      <body name="user_hand" pos="0.33 -0.22 0.97">
        <geom name="user_hand" type="sphere" size="0.045" rgba="0.95 0.75 0.6 1" group="2"
              contype="0" conaffinity="0"/>
      </body>
    </body>

    <body name="person0" mocap="true" pos="-2 -2 0">
      <geom name="person0_torso" type="capsule" fromto="0 0 0.85 0 0 1.35" size="0.16" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person0_legs" type="capsule" fromto="0 0 0.1 0 0 0.85" size="0.12" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person0_head" type="sphere" pos="0 0 1.6" size="0.11" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person0_larm" type="capsule" fromto="0 0.21 1.35 0 0.23 0.85" size="0.04" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person0_rarm" type="capsule" fromto="0 -0.21 1.35 0.3 -0.22 1.0" size="0.04" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <body name="person0_hand" pos="0.33 -0.22 0.97">
        <geom name="person0_hand" type="sphere" size="0.045" rgba="0.95 0.75 0.6 1" group="2" contype="0" conaffinity="0"/>
      </body>
    </body>

    <body name="person1" mocap="true" pos="-3 -2 0">
      <geom name="person1_torso" type="capsule" fromto="0 0 0.85 0 0 1.35" size="0.16" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person1_legs" type="capsule" fromto="0 0 0.1 0 0 0.85" size="0.12" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person1_head" type="sphere" pos="0 0 1.6" size="0.11" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person1_larm" type="capsule" fromto="0 0.21 1.35 0 0.23 0.85" size="0.04" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person1_rarm" type="capsule" fromto="0 -0.21 1.35 0.3 -0.22 1.0" size="0.04" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <body name="person1_hand" pos="0.33 -0.22 0.97">
        <geom name="person1_hand" type="sphere" size="0.045" rgba="0.95 0.75 0.6 1" group="2" contype="0" conaffinity="0"/>
      </body>
    </body>

    <body name="person2" mocap="true" pos="-4 -2 0">
      <geom name="person2_torso" type="capsule" fromto="0 0 0.85 0 0 1.35" size="0.16" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person2_legs" type="capsule" fromto="0 0 0.1 0 0 0.85" size="0.12" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person2_head" type="sphere" pos="0 0 1.6" size="0.11" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person2_larm" type="capsule" fromto="0 0.21 1.35 0 0.23 0.85" size="0.04" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person2_rarm" type="capsule" fromto="0 -0.21 1.35 0.3 -0.22 1.0" size="0.04" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <body name="person2_hand" pos="0.33 -0.22 0.97">
        <geom name="person2_hand" type="sphere" size="0.045" rgba="0.95 0.75 0.6 1" group="2" contype="0" conaffinity="0"/>
      </body>
    </body>

    <body name="person3" mocap="true" pos="-5 -2 0">
      <geom name="person3_torso" type="capsule" fromto="0 0 0.85 0 0 1.35" size="0.16" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person3_legs" type="capsule" fromto="0 0 0.1 0 0 0.85" size="0.12" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person3_head" type="sphere" pos="0 0 1.6" size="0.11" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person3_larm" type="capsule" fromto="0 0.21 1.35 0 0.23 0.85" size="0.04" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person3_rarm" type="capsule" fromto="0 -0.21 1.35 0.3 -0.22 1.0" size="0.04" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <body name="person3_hand" pos="0.33 -0.22 0.97">
        <geom name="person3_hand" type="sphere" size="0.045" rgba="0.95 0.75 0.6 1" group="2" contype="0" conaffinity="0"/>
      </body>
    </body>

    <body name="person4" mocap="true" pos="-6 -2 0">
      <geom name="person4_torso" type="capsule" fromto="0 0 0.85 0 0 1.35" size="0.16" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person4_legs" type="capsule" fromto="0 0 0.1 0 0 0.85" size="0.12" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person4_head" type="sphere" pos="0 0 1.6" size="0.11" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person4_larm" type="capsule" fromto="0 0.21 1.35 0 0.23 0.85" size="0.04" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person4_rarm" type="capsule" fromto="0 -0.21 1.35 0.3 -0.22 1.0" size="0.04" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <body name="person4_hand" pos="0.33 -0.22 0.97">
        <geom name="person4_hand" type="sphere" size="0.045" rgba="0.95 0.75 0.6 1" group="2" contype="0" conaffinity="0"/>
      </body>
    </body>

    <body name="person5" mocap="true" pos="-7 -2 0">
      <geom name="person5_torso" type="capsule" fromto="0 0 0.85 0 0 1.35" size="0.16" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person5_legs" type="capsule" fromto="0 0 0.1 0 0 0.85" size="0.12" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person5_head" type="sphere" pos="0 0 1.6" size="0.11" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person5_larm" type="capsule" fromto="0 0.21 1.35 0 0.23 0.85" size="0.04" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <geom name="person5_rarm" type="capsule" fromto="0 -0.21 1.35 0.3 -0.22 1.0" size="0.04" rgba="0.6 0.6 0.6 1" group="2" contype="0" conaffinity="0"/>
      <body name="person5_hand" pos="0.33 -0.22 0.97">
        <geom name="person5_hand" type="sphere" size="0.045" rgba="0.95 0.75 0.6 1" group="2" contype="0" conaffinity="0"/>
      </body>
    </body>

    <body name="robot" pos="0 0 0" childclass="robot">
      <joint name="base_x" type="slide" axis="1 0 0" damping="0"/>
      <joint name="base_y" type="slide" axis="0 1 0" damping="0"/>
      <joint name="base_yaw" type="hinge" axis="0 0 1" damping="0"/>
      <inertial pos="0 0 0.6" mass="40" diaginertia="2.5 2.5 1.5"/>
      <geom name="base_collision" type="cylinder" pos="0 0 0.55" size="0.25 0.5" rgba="0 0 0 0"
            contype="4" conaffinity="0" mass="0"/>
      <geom name="pelvis" type="box" pos="0 0 0.9" size="0.1 0.16 0.07" rgba="0.35 0.35 0.4 1"/>
      
      <body name="l_thigh" pos="0 0.1 0.85">
        <joint name="l_hip" axis="0 1 0" range="-60 60"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.06" rgba="0.35 0.35 0.4 1"/>
        <body name="l_shin" pos="0 0 -0.41">
          <joint name="l_knee" axis="0 1 0" range="0 120"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.38" size="0.05" rgba="0.35 0.35 0.4 1"/>
          <geom type="box" pos="0.05 0 -0.41" size="0.11 0.05 0.025" rgba="0.2 0.2 0.2 1"/>
        </body>
      </body>
      <body name="r_thigh" pos="0 -0.1 0.85">
        <joint name="r_hip" axis="0 1 0" range="-60 60"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.06" rgba="0.35 0.35 0.4 1"/>
        <body name="r_shin" pos="0 0 -0.41">
          <joint name="r_knee" axis="0 1 0" range="0 120"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.38" size="0.05" rgba="0.35 0.35 0.4 1"/>
          <geom type="box" pos="0.05 0 -0.41" size="0.11 0.05 0.025" rgba="0.2 0.2 0.2 1"/>
        </body>
      </body>
      <body name="torso" pos="0 0 0.9">
        <joint name="waist" axis="0 1 0" range="-5 45"/>
        <geom name="torso" type="box" pos="0 0 0.22" size="0.11 0.17 0.2" rgba="0.9 0.9 0.92 1"/>
        <geom type="capsule" fromto="0 -0.2 0.38 0 0.2 0.38" size="0.05" rgba="0.9 0.9 0.92 1"/>
        <body name="neck" pos="0 0 0.46">
          <joint name="head_pan" axis="0 0 1" range="-100 100"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.06" size="0.04" rgba="0.75 0.75 0.8 1"/>
          <body name="head" pos="0 0 0.1">
            <joint name="head_tilt" axis="0 1 0" range="-40 60"/>
            <geom name="head" type="sphere" size="0.1" rgba="0.9 0.9 0.92 1"/>
            <geom type="box" pos="0.085 0 0.01" size="0.025 0.07 0.03" rgba="0.1 0.1 0.15 1"/>
            <site name="eye" pos="0.11 0 0.01" size="0.01"/>
          </body>
        </body>
        <body name="l_shoulder" pos="0 0.22 0.38">
          <joint name="l_shoulder_pitch" axis="0 1 0" range="-175 60"/>
          <joint name="l_shoulder_roll" axis="1 0 0" range="-20 95"/>
          <joint name="l_shoulder_yaw" axis="0 0 1" range="-100 100"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.32" size="0.045" rgba="0.75 0.75 0.8 1"/>
          <body name="l_forearm" pos="0 0 -0.32">
            <joint name="l_elbow" axis="0 1 0" range="-150 0"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.04" rgba="0.75 0.75 0.8 1"/>
            <body name="l_hand" pos="0 0 -0.3">
              <joint name="l_wrist_pitch" axis="0 1 0" range="-120 160"/>
              <joint name="l_wrist_roll" axis="0 0 1" range="-120 120"/>
              <geom name="l_palm" type="box" pos="0 0 -0.03" size="0.03 0.06 0.03" rgba="0.3 0.3 0.35 1"/>
              <site name="l_grasp" pos="0 0 -0.105" size="0.01" rgba="1 1 0 0.3"/>
              <body name="l_finger_a" pos="0 0 -0.06">
                <joint name="l_finger_a" type="slide" axis="0 1 0" range="0 0.1"/>
                <geom name="l_finger_a" type="box" pos="0 0.008 -0.035" size="0.012 0.008 0.035"
                      rgba="0.2 0.2 0.2 1" contype="2" conaffinity="0" friction="1.5 0.02 0.002" condim="4"/>
              </body>
              <body name="l_finger_b" pos="0 0 -0.06">
                <joint name="l_finger_b" type="slide" axis="0 -1 0" range="0 0.1"/>
                <geom name="l_finger_b" type="box" pos="0 -0.008 -0.035" size="0.012 0.008 0.035"
                      rgba="0.2 0.2 0.2 1" contype="2" conaffinity="0" friction="1.5 0.02 0.002" condim="4"/>
              </body>
            </body>
          </body>
        </body>
        <body name="r_shoulder" pos="0 -0.22 0.38">
          <joint name="r_shoulder_pitch" axis="0 1 0" range="-175 60"/>
          <joint name="r_shoulder_roll" axis="1 0 0" range="-95 20"/>
          <joint name="r_shoulder_yaw" axis="0 0 1" range="-100 100"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.32" size="0.045" rgba="0.75 0.75 0.8 1"/>
          <body name="r_forearm" pos="0 0 -0.32">
            <joint name="r_elbow" axis="0 1 0" range="-150 0"/>
            <geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.04" rgba="0.75 0.75 0.8 1"/>
            <body name="r_hand" pos="0 0 -0.3">
              <joint name="r_wrist_pitch" axis="0 1 0" range="-120 160"/>
              <joint name="r_wrist_roll" axis="0 0 1" range="-120 120"/>
              <geom name="r_palm" type="box" pos="0 0 -0.03" size="0.03 0.06 0.03" rgba="0.3 0.3 0.35 1"/>
              <site name="r_grasp" pos="0 0 -0.105" size="0.01" rgba="1 1 0 0.3"/>
              <body name="r_finger_a" pos="0 0 -0.06">
                <joint name="r_finger_a" type="slide" axis="0 1 0" range="0 0.1"/>
                <geom name="r_finger_a" type="box" pos="0 0.008 -0.035" size="0.012 0.008 0.035"
                      rgba="0.2 0.2 0.2 1" contype="2" conaffinity="0" friction="1.5 0.02 0.002" condim="4"/>
              </body>
              <body name="r_finger_b" pos="0 0 -0.06">
                <joint name="r_finger_b" type="slide" axis="0 -1 0" range="0 0.1"/>
                <geom name="r_finger_b" type="box" pos="0 -0.008 -0.035" size="0.012 0.008 0.035"
                      rgba="0.2 0.2 0.2 1" contype="2" conaffinity="0" friction="1.5 0.02 0.002" condim="4"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <velocity name="base_x" joint="base_x" kv="3000" ctrlrange="-2 2" forcerange="-800 800"/>
    <velocity name="base_y" joint="base_y" kv="3000" ctrlrange="-2 2" forcerange="-800 800"/>
    <velocity name="base_yaw" joint="base_yaw" kv="400" ctrlrange="-3 3" forcerange="-400 400"/>
    <position name="waist" joint="waist" kp="600" kv="40" ctrlrange="-0.09 0.79"/>
    <position name="head_pan" joint="head_pan" kp="40" kv="2" ctrlrange="-1.75 1.75"/>
    <position name="head_tilt" joint="head_tilt" kp="40" kv="2" ctrlrange="-0.7 1.05"/>
    <position name="l_shoulder_pitch" joint="l_shoulder_pitch" kp="300" kv="20" inheritrange="1"/>
    <position name="l_shoulder_roll" joint="l_shoulder_roll" kp="300" kv="20" inheritrange="1"/>
    <position name="l_shoulder_yaw" joint="l_shoulder_yaw" kp="300" kv="20" inheritrange="1"/>
    <position name="l_elbow" joint="l_elbow" kp="150" kv="10" inheritrange="1"/>
    <position name="l_wrist_pitch" joint="l_wrist_pitch" kp="150" kv="10" inheritrange="1"/>
    <position name="l_wrist_roll" joint="l_wrist_roll" kp="150" kv="10" inheritrange="1"/>
    <position name="l_finger_a" joint="l_finger_a" kp="300" kv="10" ctrlrange="0 0.1" forcerange="-15 15"/>
    <position name="l_finger_b" joint="l_finger_b" kp="300" kv="10" ctrlrange="0 0.1" forcerange="-15 15"/>
    <position name="l_hip" joint="l_hip" kp="200" kv="10" inheritrange="1"/>
    <position name="l_knee" joint="l_knee" kp="200" kv="10" inheritrange="1"/>
    <position name="r_shoulder_pitch" joint="r_shoulder_pitch" kp="300" kv="20" inheritrange="1"/>
    <position name="r_shoulder_roll" joint="r_shoulder_roll" kp="300" kv="20" inheritrange="1"/>
    <position name="r_shoulder_yaw" joint="r_shoulder_yaw" kp="300" kv="20" inheritrange="1"/>
    <position name="r_elbow" joint="r_elbow" kp="150" kv="10" inheritrange="1"/>
    <position name="r_wrist_pitch" joint="r_wrist_pitch" kp="150" kv="10" inheritrange="1"/>
    <position name="r_wrist_roll" joint="r_wrist_roll" kp="150" kv="10" inheritrange="1"/>
    <position name="r_finger_a" joint="r_finger_a" kp="300" kv="10" ctrlrange="0 0.1" forcerange="-15 15"/>
    <position name="r_finger_b" joint="r_finger_b" kp="300" kv="10" ctrlrange="0 0.1" forcerange="-15 15"/>
    <position name="r_hip" joint="r_hip" kp="200" kv="10" inheritrange="1"/>
    <position name="r_knee" joint="r_knee" kp="200" kv="10" inheritrange="1"/>
  </actuator>
  <equality>
    <weld name="r_hand:red_cup" body1="r_hand" body2="red_cup" active="false" solref="0.01 1"/>
    <weld name="l_hand:red_cup" body1="l_hand" body2="red_cup" active="false" solref="0.01 1"/>
    <weld name="user_hand:red_cup" body1="user_hand" body2="red_cup" active="false" solref="0.01 1"/>
    <weld name="person0_hand:red_cup" body1="person0_hand" body2="red_cup" active="false" solref="0.01 1"/>
    <weld name="person1_hand:red_cup" body1="person1_hand" body2="red_cup" active="false" solref="0.01 1"/>
    <weld name="person2_hand:red_cup" body1="person2_hand" body2="red_cup" active="false" solref="0.01 1"/>
    <weld name="person3_hand:red_cup" body1="person3_hand" body2="red_cup" active="false" solref="0.01 1"/>
    <weld name="person4_hand:red_cup" body1="person4_hand" body2="red_cup" active="false" solref="0.01 1"/>
    <weld name="person5_hand:red_cup" body1="person5_hand" body2="red_cup" active="false" solref="0.01 1"/>
    <weld name="r_hand:blue_cup" body1="r_hand" body2="blue_cup" active="false" solref="0.01 1"/>
    <weld name="l_hand:blue_cup" body1="l_hand" body2="blue_cup" active="false" solref="0.01 1"/>
    <weld name="user_hand:blue_cup" body1="user_hand" body2="blue_cup" active="false" solref="0.01 1"/>
    <weld name="person0_hand:blue_cup" body1="person0_hand" body2="blue_cup" active="false" solref="0.01 1"/>
    <weld name="person1_hand:blue_cup" body1="person1_hand" body2="blue_cup" active="false" solref="0.01 1"/>
    <weld name="person2_hand:blue_cup" body1="person2_hand" body2="blue_cup" active="false" solref="0.01 1"/>
    <weld name="person3_hand:blue_cup" body1="person3_hand" body2="blue_cup" active="false" solref="0.01 1"/>
    <weld name="person4_hand:blue_cup" body1="person4_hand" body2="blue_cup" active="false" solref="0.01 1"/>
    <weld name="person5_hand:blue_cup" body1="person5_hand" body2="blue_cup" active="false" solref="0.01 1"/>
    <weld name="r_hand:glass" body1="r_hand" body2="glass" active="false" solref="0.01 1"/>
    <weld name="l_hand:glass" body1="l_hand" body2="glass" active="false" solref="0.01 1"/>
    <weld name="user_hand:glass" body1="user_hand" body2="glass" active="false" solref="0.01 1"/>
    <weld name="person0_hand:glass" body1="person0_hand" body2="glass" active="false" solref="0.01 1"/>
    <weld name="person1_hand:glass" body1="person1_hand" body2="glass" active="false" solref="0.01 1"/>
    <weld name="person2_hand:glass" body1="person2_hand" body2="glass" active="false" solref="0.01 1"/>
    <weld name="person3_hand:glass" body1="person3_hand" body2="glass" active="false" solref="0.01 1"/>
    <weld name="person4_hand:glass" body1="person4_hand" body2="glass" active="false" solref="0.01 1"/>
    <weld name="person5_hand:glass" body1="person5_hand" body2="glass" active="false" solref="0.01 1"/>
    <weld name="r_hand:water_bottle" body1="r_hand" body2="water_bottle" active="false" solref="0.01 1"/>
    <weld name="l_hand:water_bottle" body1="l_hand" body2="water_bottle" active="false" solref="0.01 1"/>
    <weld name="user_hand:water_bottle" body1="user_hand" body2="water_bottle" active="false" solref="0.01 1"/>
    <weld name="person0_hand:water_bottle" body1="person0_hand" body2="water_bottle" active="false" solref="0.01 1"/>
    <weld name="person1_hand:water_bottle" body1="person1_hand" body2="water_bottle" active="false" solref="0.01 1"/>
    <weld name="person2_hand:water_bottle" body1="person2_hand" body2="water_bottle" active="false" solref="0.01 1"/>
    <weld name="person3_hand:water_bottle" body1="person3_hand" body2="water_bottle" active="false" solref="0.01 1"/>
    <weld name="person4_hand:water_bottle" body1="person4_hand" body2="water_bottle" active="false" solref="0.01 1"/>
    <weld name="person5_hand:water_bottle" body1="person5_hand" body2="water_bottle" active="false" solref="0.01 1"/>
    <weld name="r_hand:blue_book" body1="r_hand" body2="blue_book" active="false" solref="0.01 1"/>
    <weld name="l_hand:blue_book" body1="l_hand" body2="blue_book" active="false" solref="0.01 1"/>
    <weld name="user_hand:blue_book" body1="user_hand" body2="blue_book" active="false" solref="0.01 1"/>
    <weld name="person0_hand:blue_book" body1="person0_hand" body2="blue_book" active="false" solref="0.01 1"/>
    <weld name="person1_hand:blue_book" body1="person1_hand" body2="blue_book" active="false" solref="0.01 1"/>
    <weld name="person2_hand:blue_book" body1="person2_hand" body2="blue_book" active="false" solref="0.01 1"/>
    <weld name="person3_hand:blue_book" body1="person3_hand" body2="blue_book" active="false" solref="0.01 1"/>
    <weld name="person4_hand:blue_book" body1="person4_hand" body2="blue_book" active="false" solref="0.01 1"/>
    <weld name="person5_hand:blue_book" body1="person5_hand" body2="blue_book" active="false" solref="0.01 1"/>
    <weld name="r_hand:red_book" body1="r_hand" body2="red_book" active="false" solref="0.01 1"/>
    <weld name="l_hand:red_book" body1="l_hand" body2="red_book" active="false" solref="0.01 1"/>
    <weld name="user_hand:red_book" body1="user_hand" body2="red_book" active="false" solref="0.01 1"/>
    <weld name="person0_hand:red_book" body1="person0_hand" body2="red_book" active="false" solref="0.01 1"/>
    <weld name="person1_hand:red_book" body1="person1_hand" body2="red_book" active="false" solref="0.01 1"/>
    <weld name="person2_hand:red_book" body1="person2_hand" body2="red_book" active="false" solref="0.01 1"/>
    <weld name="person3_hand:red_book" body1="person3_hand" body2="red_book" active="false" solref="0.01 1"/>
    <weld name="person4_hand:red_book" body1="person4_hand" body2="red_book" active="false" solref="0.01 1"/>
    <weld name="person5_hand:red_book" body1="person5_hand" body2="red_book" active="false" solref="0.01 1"/>
    <weld name="r_hand:apple" body1="r_hand" body2="apple" active="false" solref="0.01 1"/>
    <weld name="l_hand:apple" body1="l_hand" body2="apple" active="false" solref="0.01 1"/>
    <weld name="user_hand:apple" body1="user_hand" body2="apple" active="false" solref="0.01 1"/>
    <weld name="person0_hand:apple" body1="person0_hand" body2="apple" active="false" solref="0.01 1"/>
    <weld name="person1_hand:apple" body1="person1_hand" body2="apple" active="false" solref="0.01 1"/>
    <weld name="person2_hand:apple" body1="person2_hand" body2="apple" active="false" solref="0.01 1"/>
    <weld name="person3_hand:apple" body1="person3_hand" body2="apple" active="false" solref="0.01 1"/>
    <weld name="person4_hand:apple" body1="person4_hand" body2="apple" active="false" solref="0.01 1"/>
    <weld name="person5_hand:apple" body1="person5_hand" body2="apple" active="false" solref="0.01 1"/>
    <weld name="r_hand:phone" body1="r_hand" body2="phone" active="false" solref="0.01 1"/>
    <weld name="l_hand:phone" body1="l_hand" body2="phone" active="false" solref="0.01 1"/>
    <weld name="user_hand:phone" body1="user_hand" body2="phone" active="false" solref="0.01 1"/>
    <weld name="person0_hand:phone" body1="person0_hand" body2="phone" active="false" solref="0.01 1"/>
    <weld name="person1_hand:phone" body1="person1_hand" body2="phone" active="false" solref="0.01 1"/>
    <weld name="person2_hand:phone" body1="person2_hand" body2="phone" active="false" solref="0.01 1"/>
    <weld name="person3_hand:phone" body1="person3_hand" body2="phone" active="false" solref="0.01 1"/>
    <weld name="person4_hand:phone" body1="person4_hand" body2="phone" active="false" solref="0.01 1"/>
    <weld name="person5_hand:phone" body1="person5_hand" body2="phone" active="false" solref="0.01 1"/>
    <weld name="r_hand:keys" body1="r_hand" body2="keys" active="false" solref="0.01 1"/>
    <weld name="l_hand:keys" body1="l_hand" body2="keys" active="false" solref="0.01 1"/>
    <weld name="user_hand:keys" body1="user_hand" body2="keys" active="false" solref="0.01 1"/>
    <weld name="person0_hand:keys" body1="person0_hand" body2="keys" active="false" solref="0.01 1"/>
    <weld name="person1_hand:keys" body1="person1_hand" body2="keys" active="false" solref="0.01 1"/>
    <weld name="person2_hand:keys" body1="person2_hand" body2="keys" active="false" solref="0.01 1"/>
    <weld name="person3_hand:keys" body1="person3_hand" body2="keys" active="false" solref="0.01 1"/>
    <weld name="person4_hand:keys" body1="person4_hand" body2="keys" active="false" solref="0.01 1"/>
    <weld name="person5_hand:keys" body1="person5_hand" body2="keys" active="false" solref="0.01 1"/>
    <weld name="r_hand:green_ball" body1="r_hand" body2="green_ball" active="false" solref="0.01 1"/>
    <weld name="l_hand:green_ball" body1="l_hand" body2="green_ball" active="false" solref="0.01 1"/>
    <weld name="user_hand:green_ball" body1="user_hand" body2="green_ball" active="false" solref="0.01 1"/>
    <weld name="person0_hand:green_ball" body1="person0_hand" body2="green_ball" active="false" solref="0.01 1"/>
    <weld name="person1_hand:green_ball" body1="person1_hand" body2="green_ball" active="false" solref="0.01 1"/>
    <weld name="person2_hand:green_ball" body1="person2_hand" body2="green_ball" active="false" solref="0.01 1"/>
    <weld name="person3_hand:green_ball" body1="person3_hand" body2="green_ball" active="false" solref="0.01 1"/>
    <weld name="person4_hand:green_ball" body1="person4_hand" body2="green_ball" active="false" solref="0.01 1"/>
    <weld name="person5_hand:green_ball" body1="person5_hand" body2="green_ball" active="false" solref="0.01 1"/>
  </equality>
  <custom>
    <text name="category:red_cup" data="tableware"/>
    <text name="category:blue_cup" data="tableware"/>
    <text name="category:glass" data="tableware"/>
    <text name="category:water_bottle" data="drink"/>
    <text name="category:blue_book" data="book"/>
    <text name="category:red_book" data="book"/>
    <text name="category:apple" data="fruit"/>
    <text name="category:phone" data="electronics"/>
    <text name="category:keys" data="personal item"/>
    <text name="category:green_ball" data="toy"/>
  </custom>
</mujoco>
