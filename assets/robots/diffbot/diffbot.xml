<!--
  diffbot: a compact differential-drive warehouse robot (AMR) with a 360-beam planar lidar.

  Every parameter below, and where it comes from, is listed in README.md.
  The machine-readable parameters live in <custom><numeric>: code reads them from the compiled
  model (warehouse_mj.robot.RobotSpec), never from copied constants.

  Collision bits (contype / conaffinity), shared with the warehouse generator:
    bit 0 (1): ground contact.   floor: conaffinity 1;  wheels and casters: contype 1.
    bit 1 (2): robot envelope.   chassis: contype 2;    racks, walls, people, AGVs, debris: conaffinity 2.
  So wheels touch only the floor, the chassis touches only obstacles, obstacles never touch each other.

  The lidar block between the markers is written by tools/write_lidar_block.py from the lidar
  numerics; tests/test_assets.py fails if the two disagree.
-->
<mujoco model="diffbot">
  <compiler angle="radian" autolimits="true"/>

  <!-- 10 ms physics with implicit velocity servos: the coarsest step the project allows. -->
  <option timestep="0.01" integrator="implicitfast"/>

  <!-- Each MjData reserves this arena; the default (13.6 MB) is wasteful when many are held. -->
  <size memory="2M"/>

  <custom>
    <numeric name="wheel_radius_m" data="0.075"/>
    <numeric name="track_width_m" data="0.45"/>
    <numeric name="max_linear_speed_mps" data="1.5"/>
    <numeric name="max_angular_speed_radps" data="2.0"/>
    <numeric name="max_accel_mps2" data="2.0"/>
    <numeric name="max_decel_mps2" data="2.0"/>
    <numeric name="max_wheel_torque_nm" data="3.72"/>
    <numeric name="footprint_length_m" data="0.70"/>
    <numeric name="footprint_width_m" data="0.50"/>
    <numeric name="lidar_beams" data="360"/>
    <numeric name="lidar_angle_min_rad" data="0.0"/>
    <numeric name="lidar_angle_increment_rad" data="0.017453292519943295"/>
    <numeric name="lidar_range_min_m" data="0.12"/>
    <numeric name="lidar_range_max_m" data="12.0"/>
    <numeric name="lidar_no_return_m" data="-1"/>
    <numeric name="lidar_x_m" data="0.0"/>
    <numeric name="lidar_height_m" data="0.20"/>
    <numeric name="lidar_rate_hz" data="10"/>
    <!-- The conditions the robot is specified for (README.md): what a worst-case stop must hold in. -->
    <numeric name="rated_payload_kg" data="50"/>
    <numeric name="min_floor_friction_scale" data="0.5"/>
    <numeric name="min_motor_strength_scale" data="0.8"/>
    <numeric name="lidar_latency_budget_ms" data="120"/>
    <numeric name="actuation_latency_budget_ms" data="80"/>
  </custom>

  <default>
    <default class="diffbot">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
        <default class="chassis">
          <geom type="box" contype="2" conaffinity="0" rgba="0.95 0.55 0.1 1"/>
        </default>
        <default class="wheel">
          <!-- A thin ellipsoid: one contact at the middle of the tread, like a crowned tyre.
               A flat cylinder makes two rim contacts that scrub in turns (-22% yaw rate measured). -->
          <geom type="ellipsoid" size="0.075 0.02 0.075" mass="1.5" contype="1" conaffinity="0"
                condim="3" rgba="0.1 0.1 0.1 1"/>
        </default>
        <default class="caster">
          <!-- Passive casters are frictionless spheres: priority makes their condim 1 win over the floor's. -->
          <geom type="sphere" size="0.03" mass="0.2" contype="1" conaffinity="0" condim="1" priority="2"
                rgba="0.3 0.3 0.3 1"/>
        </default>
      </default>
      <default class="caster_suspension">
        <!-- Sprung casters, as on real AMRs: each presses 35 N (5000 N/m preloaded 7 mm) and the
             drive wheels carry the rest of the weight, whatever their radius within +-1 cm. Rigid
             casters at wheel height took half the load, and 0.4 mm of tyre wear left the wheels
             in the air. Armature (1 kg) keeps the light caster's spring stable at 10 ms steps: at 0.5
             the chassis pitched in a 7 Hz limit cycle whenever it drove (+-1.8% speed ripple). -->
        <joint type="slide" axis="0 0 1" stiffness="5000" springref="-0.007" damping="300" armature="1.0"
               range="-0.01 0.01"/>
      </default>
      <default class="wheel_joint">
        <joint type="hinge" axis="0 1 0" damping="0.01"/>
      </default>
      <default class="wheel_motor">
        <!-- ctrl is the wheel's angular velocity in rad/s: 20 rad/s x 0.075 m = 1.5 m/s.
             forcerange is the torque limit that bounds acceleration and deceleration at 2.0 m/s^2. -->
        <velocity kv="20" ctrlrange="-20 20" forcerange="-3.72 3.72"/>
      </default>
      <default class="lidar_beam">
        <site type="sphere" size="0.005" group="4" rgba="0 0.8 1 0.5"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- base: origin on the axle line, 0.075 m above the floor, +x forward. -->
    <body name="base" childclass="diffbot" pos="0 0 0.075">
      <freejoint name="root"/>
      <!-- Footprint 0.70 x 0.50 m, 0.04 m ground clearance, 0.35 m tall: the contact envelope. -->
      <geom name="chassis" class="chassis" size="0.35 0.25 0.155" pos="0 0 0.12" mass="45"/>
      <geom name="body_visual" class="visual" type="box" size="0.35 0.25 0.155" pos="0 0 0.12"
            rgba="0.95 0.55 0.1 1"/>
      <geom name="scanner_band" class="visual" type="box" size="0.352 0.252 0.03" pos="0 0 0.125"
            rgba="0.12 0.12 0.12 1"/>
      <geom name="deck" class="visual" type="box" size="0.33 0.23 0.005" pos="0 0 0.28"
            rgba="0.5 0.5 0.5 1"/>
      <body name="left_wheel" pos="0 0.225 0">
        <joint name="left_wheel" class="wheel_joint"/>
        <geom name="left_wheel" class="wheel"/>
        <geom name="left_wheel_visual" class="visual" type="cylinder" size="0.075 0.02" zaxis="0 1 0"
              rgba="0.1 0.1 0.1 1"/>
      </body>
      <body name="right_wheel" pos="0 -0.225 0">
        <joint name="right_wheel" class="wheel_joint"/>
        <geom name="right_wheel" class="wheel"/>
        <geom name="right_wheel_visual" class="visual" type="cylinder" size="0.075 0.02" zaxis="0 1 0"
              rgba="0.1 0.1 0.1 1"/>
      </body>
      <body name="caster_front" pos="0.28 0 -0.045">
        <joint name="caster_front" class="caster_suspension"/>
        <geom name="caster_front" class="caster"/>
      </body>
      <body name="caster_rear" pos="-0.28 0 -0.045">
        <joint name="caster_rear" class="caster_suspension"/>
        <geom name="caster_rear" class="caster"/>
      </body>
      <!-- lidar:begin -->
      <site name="lidar_000" class="lidar_beam" pos="0 0 0.125" zaxis="1.000000000 0.000000000 0"/>
      <site name="lidar_001" class="lidar_beam" pos="0 0 0.125" zaxis="0.999847695 0.017452406 0"/>
      <site name="lidar_002" class="lidar_beam" pos="0 0 0.125" zaxis="0.999390827 0.034899497 0"/>
      <site name="lidar_003" class="lidar_beam" pos="0 0 0.125" zaxis="0.998629535 0.052335956 0"/>
      <site name="lidar_004" class="lidar_beam" pos="0 0 0.125" zaxis="0.997564050 0.069756474 0"/>
      <site name="lidar_005" class="lidar_beam" pos="0 0 0.125" zaxis="0.996194698 0.087155743 0"/>
      <site name="lidar_006" class="lidar_beam" pos="0 0 0.125" zaxis="0.994521895 0.104528463 0"/>
      <site name="lidar_007" class="lidar_beam" pos="0 0 0.125" zaxis="0.992546152 0.121869343 0"/>
      <site name="lidar_008" class="lidar_beam" pos="0 0 0.125" zaxis="0.990268069 0.139173101 0"/>
      <site name="lidar_009" class="lidar_beam" pos="0 0 0.125" zaxis="0.987688341 0.156434465 0"/>
      <site name="lidar_010" class="lidar_beam" pos="0 0 0.125" zaxis="0.984807753 0.173648178 0"/>
      <site name="lidar_011" class="lidar_beam" pos="0 0 0.125" zaxis="0.981627183 0.190808995 0"/>
      <site name="lidar_012" class="lidar_beam" pos="0 0 0.125" zaxis="0.978147601 0.207911691 0"/>
      <site name="lidar_013" class="lidar_beam" pos="0 0 0.125" zaxis="0.974370065 0.224951054 0"/>
      <site name="lidar_014" class="lidar_beam" pos="0 0 0.125" zaxis="0.970295726 0.241921896 0"/>
      <site name="lidar_015" class="lidar_beam" pos="0 0 0.125" zaxis="0.965925826 0.258819045 0"/>
      <site name="lidar_016" class="lidar_beam" pos="0 0 0.125" zaxis="0.961261696 0.275637356 0"/>
      <site name="lidar_017" class="lidar_beam" pos="0 0 0.125" zaxis="0.956304756 0.292371705 0"/>
      <site name="lidar_018" class="lidar_beam" pos="0 0 0.125" zaxis="0.951056516 0.309016994 0"/>
      <site name="lidar_019" class="lidar_beam" pos="0 0 0.125" zaxis="0.945518576 0.325568154 0"/>
      <site name="lidar_020" class="lidar_beam" pos="0 0 0.125" zaxis="0.939692621 0.342020143 0"/>
      <site name="lidar_021" class="lidar_beam" pos="0 0 0.125" zaxis="0.933580426 0.358367950 0"/>
      <site name="lidar_022" class="lidar_beam" pos="0 0 0.125" zaxis="0.927183855 0.374606593 0"/>
      <site name="lidar_023" class="lidar_beam" pos="0 0 0.125" zaxis="0.920504853 0.390731128 0"/>
      <site name="lidar_024" class="lidar_beam" pos="0 0 0.125" zaxis="0.913545458 0.406736643 0"/>
      <site name="lidar_025" class="lidar_beam" pos="0 0 0.125" zaxis="0.906307787 0.422618262 0"/>
      <site name="lidar_026" class="lidar_beam" pos="0 0 0.125" zaxis="0.898794046 0.438371147 0"/>
      <site name="lidar_027" class="lidar_beam" pos="0 0 0.125" zaxis="0.891006524 0.453990500 0"/>
      <site name="lidar_028" class="lidar_beam" pos="0 0 0.125" zaxis="0.882947593 0.469471563 0"/>
      <site name="lidar_029" class="lidar_beam" pos="0 0 0.125" zaxis="0.874619707 0.484809620 0"/>
      <site name="lidar_030" class="lidar_beam" pos="0 0 0.125" zaxis="0.866025404 0.500000000 0"/>
      <site name="lidar_031" class="lidar_beam" pos="0 0 0.125" zaxis="0.857167301 0.515038075 0"/>
      <site name="lidar_032" class="lidar_beam" pos="0 0 0.125" zaxis="0.848048096 0.529919264 0"/>
      <site name="lidar_033" class="lidar_beam" pos="0 0 0.125" zaxis="0.838670568 0.544639035 0"/>
      <site name="lidar_034" class="lidar_beam" pos="0 0 0.125" zaxis="0.829037573 0.559192903 0"/>
      <site name="lidar_035" class="lidar_beam" pos="0 0 0.125" zaxis="0.819152044 0.573576436 0"/>
      <site name="lidar_036" class="lidar_beam" pos="0 0 0.125" zaxis="0.809016994 0.587785252 0"/>
      <site name="lidar_037" class="lidar_beam" pos="0 0 0.125" zaxis="0.798635510 0.601815023 0"/>
      <site name="lidar_038" class="lidar_beam" pos="0 0 0.125" zaxis="0.788010754 0.615661475 0"/>
      <site name="lidar_039" class="lidar_beam" pos="0 0 0.125" zaxis="0.777145961 0.629320391 0"/>
      <site name="lidar_040" class="lidar_beam" pos="0 0 0.125" zaxis="0.766044443 0.642787610 0"/>
      <site name="lidar_041" class="lidar_beam" pos="0 0 0.125" zaxis="0.754709580 0.656059029 0"/>
      <site name="lidar_042" class="lidar_beam" pos="0 0 0.125" zaxis="0.743144825 0.669130606 0"/>
      <site name="lidar_043" class="lidar_beam" pos="0 0 0.125" zaxis="0.731353702 0.681998360 0"/>
      <site name="lidar_044" class="lidar_beam" pos="0 0 0.125" zaxis="0.719339800 0.694658370 0"/>
      <site name="lidar_045" class="lidar_beam" pos="0 0 0.125" zaxis="0.707106781 0.707106781 0"/>
      <site name="lidar_046" class="lidar_beam" pos="0 0 0.125" zaxis="0.694658370 0.719339800 0"/>
      <site name="lidar_047" class="lidar_beam" pos="0 0 0.125" zaxis="0.681998360 0.731353702 0"/>
      <site name="lidar_048" class="lidar_beam" pos="0 0 0.125" zaxis="0.669130606 0.743144825 0"/>
      <site name="lidar_049" class="lidar_beam" pos="0 0 0.125" zaxis="0.656059029 0.754709580 0"/>
      <site name="lidar_050" class="lidar_beam" pos="0 0 0.125" zaxis="0.642787610 0.766044443 0"/>
      <site name="lidar_051" class="lidar_beam" pos="0 0 0.125" zaxis="0.629320391 0.777145961 0"/>
      <site name="lidar_052" class="lidar_beam" pos="0 0 0.125" zaxis="0.615661475 0.788010754 0"/>
      <site name="lidar_053" class="lidar_beam" pos="0 0 0.125" zaxis="0.601815023 0.798635510 0"/>
      <site name="lidar_054" class="lidar_beam" pos="0 0 0.125" zaxis="0.587785252 0.809016994 0"/>
      <site name="lidar_055" class="lidar_beam" pos="0 0 0.125" zaxis="0.573576436 0.819152044 0"/>
      <site name="lidar_056" class="lidar_beam" pos="0 0 0.125" zaxis="0.559192903 0.829037573 0"/>
      <site name="lidar_057" class="lidar_beam" pos="0 0 0.125" zaxis="0.544639035 0.838670568 0"/>
      <site name="lidar_058" class="lidar_beam" pos="0 0 0.125" zaxis="0.529919264 0.848048096 0"/>
      <site name="lidar_059" class="lidar_beam" pos="0 0 0.125" zaxis="0.515038075 0.857167301 0"/>
      <site name="lidar_060" class="lidar_beam" pos="0 0 0.125" zaxis="0.500000000 0.866025404 0"/>
      <site name="lidar_061" class="lidar_beam" pos="0 0 0.125" zaxis="0.484809620 0.874619707 0"/>
      <site name="lidar_062" class="lidar_beam" pos="0 0 0.125" zaxis="0.469471563 0.882947593 0"/>
      <site name="lidar_063" class="lidar_beam" pos="0 0 0.125" zaxis="0.453990500 0.891006524 0"/>
      <site name="lidar_064" class="lidar_beam" pos="0 0 0.125" zaxis="0.438371147 0.898794046 0"/>
      <site name="lidar_065" class="lidar_beam" pos="0 0 0.125" zaxis="0.422618262 0.906307787 0"/>
      <site name="lidar_066" class="lidar_beam" pos="0 0 0.125" zaxis="0.406736643 0.913545458 0"/>
      <site name="lidar_067" class="lidar_beam" pos="0 0 0.125" zaxis="0.390731128 0.920504853 0"/>
      <site name="lidar_068" class="lidar_beam" pos="0 0 0.125" zaxis="0.374606593 0.927183855 0"/>
      <site name="lidar_069" class="lidar_beam" pos="0 0 0.125" zaxis="0.358367950 0.933580426 0"/>
      <site name="lidar_070" class="lidar_beam" pos="0 0 0.125" zaxis="0.342020143 0.939692621 0"/>
      <site name="lidar_071" class="lidar_beam" pos="0 0 0.125" zaxis="0.325568154 0.945518576 0"/>
      <site name="lidar_072" class="lidar_beam" pos="0 0 0.125" zaxis="0.309016994 0.951056516 0"/>
      <site name="lidar_073" class="lidar_beam" pos="0 0 0.125" zaxis="0.292371705 0.956304756 0"/>
      <site name="lidar_074" class="lidar_beam" pos="0 0 0.125" zaxis="0.275637356 0.961261696 0"/>
      <site name="lidar_075" class="lidar_beam" pos="0 0 0.125" zaxis="0.258819045 0.965925826 0"/>
      <site name="lidar_076" class="lidar_beam" pos="0 0 0.125" zaxis="0.241921896 0.970295726 0"/>
      <site name="lidar_077" class="lidar_beam" pos="0 0 0.125" zaxis="0.224951054 0.974370065 0"/>
      <site name="lidar_078" class="lidar_beam" pos="0 0 0.125" zaxis="0.207911691 0.978147601 0"/>
      <site name="lidar_079" class="lidar_beam" pos="0 0 0.125" zaxis="0.190808995 0.981627183 0"/>
      <site name="lidar_080" class="lidar_beam" pos="0 0 0.125" zaxis="0.173648178 0.984807753 0"/>
      <site name="lidar_081" class="lidar_beam" pos="0 0 0.125" zaxis="0.156434465 0.987688341 0"/>
      <site name="lidar_082" class="lidar_beam" pos="0 0 0.125" zaxis="0.139173101 0.990268069 0"/>
      <site name="lidar_083" class="lidar_beam" pos="0 0 0.125" zaxis="0.121869343 0.992546152 0"/>
      <site name="lidar_084" class="lidar_beam" pos="0 0 0.125" zaxis="0.104528463 0.994521895 0"/>
      <site name="lidar_085" class="lidar_beam" pos="0 0 0.125" zaxis="0.087155743 0.996194698 0"/>
      <site name="lidar_086" class="lidar_beam" pos="0 0 0.125" zaxis="0.069756474 0.997564050 0"/>
      <site name="lidar_087" class="lidar_beam" pos="0 0 0.125" zaxis="0.052335956 0.998629535 0"/>
      <site name="lidar_088" class="lidar_beam" pos="0 0 0.125" zaxis="0.034899497 0.999390827 0"/>
      <site name="lidar_089" class="lidar_beam" pos="0 0 0.125" zaxis="0.017452406 0.999847695 0"/>
      <site name="lidar_090" class="lidar_beam" pos="0 0 0.125" zaxis="0.000000000 1.000000000 0"/>
      <site name="lidar_091" class="lidar_beam" pos="0 0 0.125" zaxis="-0.017452406 0.999847695 0"/>
      <site name="lidar_092" class="lidar_beam" pos="0 0 0.125" zaxis="-0.034899497 0.999390827 0"/>
      <site name="lidar_093" class="lidar_beam" pos="0 0 0.125" zaxis="-0.052335956 0.998629535 0"/>
      <site name="lidar_094" class="lidar_beam" pos="0 0 0.125" zaxis="-0.069756474 0.997564050 0"/>
      <site name="lidar_095" class="lidar_beam" pos="0 0 0.125" zaxis="-0.087155743 0.996194698 0"/>
      <site name="lidar_096" class="lidar_beam" pos="0 0 0.125" zaxis="-0.104528463 0.994521895 0"/>
      <site name="lidar_097" class="lidar_beam" pos="0 0 0.125" zaxis="-0.121869343 0.992546152 0"/>
      <site name="lidar_098" class="lidar_beam" pos="0 0 0.125" zaxis="-0.139173101 0.990268069 0"/>
      <site name="lidar_099" class="lidar_beam" pos="0 0 0.125" zaxis="-0.156434465 0.987688341 0"/>
      <site name="lidar_100" class="lidar_beam" pos="0 0 0.125" zaxis="-0.173648178 0.984807753 0"/>
      <site name="lidar_101" class="lidar_beam" pos="0 0 0.125" zaxis="-0.190808995 0.981627183 0"/>
      <site name="lidar_102" class="lidar_beam" pos="0 0 0.125" zaxis="-0.207911691 0.978147601 0"/>
      <site name="lidar_103" class="lidar_beam" pos="0 0 0.125" zaxis="-0.224951054 0.974370065 0"/>
      <site name="lidar_104" class="lidar_beam" pos="0 0 0.125" zaxis="-0.241921896 0.970295726 0"/>
      <site name="lidar_105" class="lidar_beam" pos="0 0 0.125" zaxis="-0.258819045 0.965925826 0"/>
      <site name="lidar_106" class="lidar_beam" pos="0 0 0.125" zaxis="-0.275637356 0.961261696 0"/>
      <site name="lidar_107" class="lidar_beam" pos="0 0 0.125" zaxis="-0.292371705 0.956304756 0"/>
      <site name="lidar_108" class="lidar_beam" pos="0 0 0.125" zaxis="-0.309016994 0.951056516 0"/>
      <site name="lidar_109" class="lidar_beam" pos="0 0 0.125" zaxis="-0.325568154 0.945518576 0"/>
      <site name="lidar_110" class="lidar_beam" pos="0 0 0.125" zaxis="-0.342020143 0.939692621 0"/>
      <site name="lidar_111" class="lidar_beam" pos="0 0 0.125" zaxis="-0.358367950 0.933580426 0"/>
      <site name="lidar_112" class="lidar_beam" pos="0 0 0.125" zaxis="-0.374606593 0.927183855 0"/>
      <site name="lidar_113" class="lidar_beam" pos="0 0 0.125" zaxis="-0.390731128 0.920504853 0"/>
      <site name="lidar_114" class="lidar_beam" pos="0 0 0.125" zaxis="-0.406736643 0.913545458 0"/>
      <site name="lidar_115" class="lidar_beam" pos="0 0 0.125" zaxis="-0.422618262 0.906307787 0"/>
      <site name="lidar_116" class="lidar_beam" pos="0 0 0.125" zaxis="-0.438371147 0.898794046 0"/>
      <site name="lidar_117" class="lidar_beam" pos="0 0 0.125" zaxis="-0.453990500 0.891006524 0"/>
      <site name="lidar_118" class="lidar_beam" pos="0 0 0.125" zaxis="-0.469471563 0.882947593 0"/>
      <site name="lidar_119" class="lidar_beam" pos="0 0 0.125" zaxis="-0.484809620 0.874619707 0"/>
      <site name="lidar_120" class="lidar_beam" pos="0 0 0.125" zaxis="-0.500000000 0.866025404 0"/>
      <site name="lidar_121" class="lidar_beam" pos="0 0 0.125" zaxis="-0.515038075 0.857167301 0"/>
      <site name="lidar_122" class="lidar_beam" pos="0 0 0.125" zaxis="-0.529919264 0.848048096 0"/>
      <site name="lidar_123" class="lidar_beam" pos="0 0 0.125" zaxis="-0.544639035 0.838670568 0"/>
      <site name="lidar_124" class="lidar_beam" pos="0 0 0.125" zaxis="-0.559192903 0.829037573 0"/>
      <site name="lidar_125" class="lidar_beam" pos="0 0 0.125" zaxis="-0.573576436 0.819152044 0"/>
      <site name="lidar_126" class="lidar_beam" pos="0 0 0.125" zaxis="-0.587785252 0.809016994 0"/>
      <site name="lidar_127" class="lidar_beam" pos="0 0 0.125" zaxis="-0.601815023 0.798635510 0"/>
      <site name="lidar_128" class="lidar_beam" pos="0 0 0.125" zaxis="-0.615661475 0.788010754 0"/>
      <site name="lidar_129" class="lidar_beam" pos="0 0 0.125" zaxis="-0.629320391 0.777145961 0"/>
      <site name="lidar_130" class="lidar_beam" pos="0 0 0.125" zaxis="-0.642787610 0.766044443 0"/>
      <site name="lidar_131" class="lidar_beam" pos="0 0 0.125" zaxis="-0.656059029 0.754709580 0"/>
      <site name="lidar_132" class="lidar_beam" pos="0 0 0.125" zaxis="-0.669130606 0.743144825 0"/>
      <site name="lidar_133" class="lidar_beam" pos="0 0 0.125" zaxis="-0.681998360 0.731353702 0"/>
      <site name="lidar_134" class="lidar_beam" pos="0 0 0.125" zaxis="-0.694658370 0.719339800 0"/>
      <site name="lidar_135" class="lidar_beam" pos="0 0 0.125" zaxis="-0.707106781 0.707106781 0"/>
      <site name="lidar_136" class="lidar_beam" pos="0 0 0.125" zaxis="-0.719339800 0.694658370 0"/>
      <site name="lidar_137" class="lidar_beam" pos="0 0 0.125" zaxis="-0.731353702 0.681998360 0"/>
      <site name="lidar_138" class="lidar_beam" pos="0 0 0.125" zaxis="-0.743144825 0.669130606 0"/>
      <site name="lidar_139" class="lidar_beam" pos="0 0 0.125" zaxis="-0.754709580 0.656059029 0"/>
      <site name="lidar_140" class="lidar_beam" pos="0 0 0.125" zaxis="-0.766044443 0.642787610 0"/>
      <site name="lidar_141" class="lidar_beam" pos="0 0 0.125" zaxis="-0.777145961 0.629320391 0"/>
      <site name="lidar_142" class="lidar_beam" pos="0 0 0.125" zaxis="-0.788010754 0.615661475 0"/>
      <site name="lidar_143" class="lidar_beam" pos="0 0 0.125" zaxis="-0.798635510 0.601815023 0"/>
      <site name="lidar_144" class="lidar_beam" pos="0 0 0.125" zaxis="-0.809016994 0.587785252 0"/>
      <site name="lidar_145" class="lidar_beam" pos="0 0 0.125" zaxis="-0.819152044 0.573576436 0"/>
      <site name="lidar_146" class="lidar_beam" pos="0 0 0.125" zaxis="-0.829037573 0.559192903 0"/>
      <site name="lidar_147" class="lidar_beam" pos="0 0 0.125" zaxis="-0.838670568 0.544639035 0"/>
      <site name="lidar_148" class="lidar_beam" pos="0 0 0.125" zaxis="-0.848048096 0.529919264 0"/>
      <site name="lidar_149" class="lidar_beam" pos="0 0 0.125" zaxis="-0.857167301 0.515038075 0"/>
      <site name="lidar_150" class="lidar_beam" pos="0 0 0.125" zaxis="-0.866025404 0.500000000 0"/>
      <site name="lidar_151" class="lidar_beam" pos="0 0 0.125" zaxis="-0.874619707 0.484809620 0"/>
      <site name="lidar_152" class="lidar_beam" pos="0 0 0.125" zaxis="-0.882947593 0.469471563 0"/>
      <site name="lidar_153" class="lidar_beam" pos="0 0 0.125" zaxis="-0.891006524 0.453990500 0"/>
      <site name="lidar_154" class="lidar_beam" pos="0 0 0.125" zaxis="-0.898794046 0.438371147 0"/>
      <site name="lidar_155" class="lidar_beam" pos="0 0 0.125" zaxis="-0.906307787 0.422618262 0"/>
      <site name="lidar_156" class="lidar_beam" pos="0 0 0.125" zaxis="-0.913545458 0.406736643 0"/>
      <site name="lidar_157" class="lidar_beam" pos="0 0 0.125" zaxis="-0.920504853 0.390731128 0"/>
      <site name="lidar_158" class="lidar_beam" pos="0 0 0.125" zaxis="-0.927183855 0.374606593 0"/>
      <site name="lidar_159" class="lidar_beam" pos="0 0 0.125" zaxis="-0.933580426 0.358367950 0"/>
      <site name="lidar_160" class="lidar_beam" pos="0 0 0.125" zaxis="-0.939692621 0.342020143 0"/>
      <site name="lidar_161" class="lidar_beam" pos="0 0 0.125" zaxis="-0.945518576 0.325568154 0"/>
      <site name="lidar_162" class="lidar_beam" pos="0 0 0.125" zaxis="-0.951056516 0.309016994 0"/>
      <site name="lidar_163" class="lidar_beam" pos="0 0 0.125" zaxis="-0.956304756 0.292371705 0"/>
      <site name="lidar_164" class="lidar_beam" pos="0 0 0.125" zaxis="-0.961261696 0.275637356 0"/>
      <site name="lidar_165" class="lidar_beam" pos="0 0 0.125" zaxis="-0.965925826 0.258819045 0"/>
      <site name="lidar_166" class="lidar_beam" pos="0 0 0.125" zaxis="-0.970295726 0.241921896 0"/>
      <site name="lidar_167" class="lidar_beam" pos="0 0 0.125" zaxis="-0.974370065 0.224951054 0"/>
      <site name="lidar_168" class="lidar_beam" pos="0 0 0.125" zaxis="-0.978147601 0.207911691 0"/>
      <site name="lidar_169" class="lidar_beam" pos="0 0 0.125" zaxis="-0.981627183 0.190808995 0"/>
      <site name="lidar_170" class="lidar_beam" pos="0 0 0.125" zaxis="-0.984807753 0.173648178 0"/>
      <site name="lidar_171" class="lidar_beam" pos="0 0 0.125" zaxis="-0.987688341 0.156434465 0"/>
      <site name="lidar_172" class="lidar_beam" pos="0 0 0.125" zaxis="-0.990268069 0.139173101 0"/>
      <site name="lidar_173" class="lidar_beam" pos="0 0 0.125" zaxis="-0.992546152 0.121869343 0"/>
      <site name="lidar_174" class="lidar_beam" pos="0 0 0.125" zaxis="-0.994521895 0.104528463 0"/>
      <site name="lidar_175" class="lidar_beam" pos="0 0 0.125" zaxis="-0.996194698 0.087155743 0"/>
      <site name="lidar_176" class="lidar_beam" pos="0 0 0.125" zaxis="-0.997564050 0.069756474 0"/>
      <site name="lidar_177" class="lidar_beam" pos="0 0 0.125" zaxis="-0.998629535 0.052335956 0"/>
      <site name="lidar_178" class="lidar_beam" pos="0 0 0.125" zaxis="-0.999390827 0.034899497 0"/>
      <site name="lidar_179" class="lidar_beam" pos="0 0 0.125" zaxis="-0.999847695 0.017452406 0"/>
      <site name="lidar_180" class="lidar_beam" pos="0 0 0.125" zaxis="-1.000000000 0.000000000 0"/>
      <site name="lidar_181" class="lidar_beam" pos="0 0 0.125" zaxis="-0.999847695 -0.017452406 0"/>
      <site name="lidar_182" class="lidar_beam" pos="0 0 0.125" zaxis="-0.999390827 -0.034899497 0"/>
      <site name="lidar_183" class="lidar_beam" pos="0 0 0.125" zaxis="-0.998629535 -0.052335956 0"/>
      <site name="lidar_184" class="lidar_beam" pos="0 0 0.125" zaxis="-0.997564050 -0.069756474 0"/>
      <site name="lidar_185" class="lidar_beam" pos="0 0 0.125" zaxis="-0.996194698 -0.087155743 0"/>
      <site name="lidar_186" class="lidar_beam" pos="0 0 0.125" zaxis="-0.994521895 -0.104528463 0"/>
      <site name="lidar_187" class="lidar_beam" pos="0 0 0.125" zaxis="-0.992546152 -0.121869343 0"/>
      <site name="lidar_188" class="lidar_beam" pos="0 0 0.125" zaxis="-0.990268069 -0.139173101 0"/>
      <site name="lidar_189" class="lidar_beam" pos="0 0 0.125" zaxis="-0.987688341 -0.156434465 0"/>
      <site name="lidar_190" class="lidar_beam" pos="0 0 0.125" zaxis="-0.984807753 -0.173648178 0"/>
      <site name="lidar_191" class="lidar_beam" pos="0 0 0.125" zaxis="-0.981627183 -0.190808995 0"/>
      <site name="lidar_192" class="lidar_beam" pos="0 0 0.125" zaxis="-0.978147601 -0.207911691 0"/>
      <site name="lidar_193" class="lidar_beam" pos="0 0 0.125" zaxis="-0.974370065 -0.224951054 0"/>
      <site name="lidar_194" class="lidar_beam" pos="0 0 0.125" zaxis="-0.970295726 -0.241921896 0"/>
      <site name="lidar_195" class="lidar_beam" pos="0 0 0.125" zaxis="-0.965925826 -0.258819045 0"/>
      <site name="lidar_196" class="lidar_beam" pos="0 0 0.125" zaxis="-0.961261696 -0.275637356 0"/>
      <site name="lidar_197" class="lidar_beam" pos="0 0 0.125" zaxis="-0.956304756 -0.292371705 0"/>
      <site name="lidar_198" class="lidar_beam" pos="0 0 0.125" zaxis="-0.951056516 -0.309016994 0"/>
      <site name="lidar_199" class="lidar_beam" pos="0 0 0.125" zaxis="-0.945518576 -0.325568154 0"/>
      <site name="lidar_200" class="lidar_beam" pos="0 0 0.125" zaxis="-0.939692621 -0.342020143 0"/>
      <site name="lidar_201" class="lidar_beam" pos="0 0 0.125" zaxis="-0.933580426 -0.358367950 0"/>
      <site name="lidar_202" class="lidar_beam" pos="0 0 0.125" zaxis="-0.927183855 -0.374606593 0"/>
      <site name="lidar_203" class="lidar_beam" pos="0 0 0.125" zaxis="-0.920504853 -0.390731128 0"/>
      <site name="lidar_204" class="lidar_beam" pos="0 0 0.125" zaxis="-0.913545458 -0.406736643 0"/>
      <site name="lidar_205" class="lidar_beam" pos="0 0 0.125" zaxis="-0.906307787 -0.422618262 0"/>
      <site name="lidar_206" class="lidar_beam" pos="0 0 0.125" zaxis="-0.898794046 -0.438371147 0"/>
      <site name="lidar_207" class="lidar_beam" pos="0 0 0.125" zaxis="-0.891006524 -0.453990500 0"/>
      <site name="lidar_208" class="lidar_beam" pos="0 0 0.125" zaxis="-0.882947593 -0.469471563 0"/>
      <site name="lidar_209" class="lidar_beam" pos="0 0 0.125" zaxis="-0.874619707 -0.484809620 0"/>
      <site name="lidar_210" class="lidar_beam" pos="0 0 0.125" zaxis="-0.866025404 -0.500000000 0"/>
      <site name="lidar_211" class="lidar_beam" pos="0 0 0.125" zaxis="-0.857167301 -0.515038075 0"/>
      <site name="lidar_212" class="lidar_beam" pos="0 0 0.125" zaxis="-0.848048096 -0.529919264 0"/>
      <site name="lidar_213" class="lidar_beam" pos="0 0 0.125" zaxis="-0.838670568 -0.544639035 0"/>
      <site name="lidar_214" class="lidar_beam" pos="0 0 0.125" zaxis="-0.829037573 -0.559192903 0"/>
      <site name="lidar_215" class="lidar_beam" pos="0 0 0.125" zaxis="-0.819152044 -0.573576436 0"/>
      <site name="lidar_216" class="lidar_beam" pos="0 0 0.125" zaxis="-0.809016994 -0.587785252 0"/>
      <site name="lidar_217" class="lidar_beam" pos="0 0 0.125" zaxis="-0.798635510 -0.601815023 0"/>
      <site name="lidar_218" class="lidar_beam" pos="0 0 0.125" zaxis="-0.788010754 -0.615661475 0"/>
      <site name="lidar_219" class="lidar_beam" pos="0 0 0.125" zaxis="-0.777145961 -0.629320391 0"/>
      <site name="lidar_220" class="lidar_beam" pos="0 0 0.125" zaxis="-0.766044443 -0.642787610 0"/>
      <site name="lidar_221" class="lidar_beam" pos="0 0 0.125" zaxis="-0.754709580 -0.656059029 0"/>
      <site name="lidar_222" class="lidar_beam" pos="0 0 0.125" zaxis="-0.743144825 -0.669130606 0"/>
      <site name="lidar_223" class="lidar_beam" pos="0 0 0.125" zaxis="-0.731353702 -0.681998360 0"/>
      <site name="lidar_224" class="lidar_beam" pos="0 0 0.125" zaxis="-0.719339800 -0.694658370 0"/>
      <site name="lidar_225" class="lidar_beam" pos="0 0 0.125" zaxis="-0.707106781 -0.707106781 0"/>
      <site name="lidar_226" class="lidar_beam" pos="0 0 0.125" zaxis="-0.694658370 -0.719339800 0"/>
      <site name="lidar_227" class="lidar_beam" pos="0 0 0.125" zaxis="-0.681998360 -0.731353702 0"/>
      <site name="lidar_228" class="lidar_beam" pos="0 0 0.125" zaxis="-0.669130606 -0.743144825 0"/>
      <site name="lidar_229" class="lidar_beam" pos="0 0 0.125" zaxis="-0.656059029 -0.754709580 0"/>
      <site name="lidar_230" class="lidar_beam" pos="0 0 0.125" zaxis="-0.642787610 -0.766044443 0"/>
      <site name="lidar_231" class="lidar_beam" pos="0 0 0.125" zaxis="-0.629320391 -0.777145961 0"/>
      <site name="lidar_232" class="lidar_beam" pos="0 0 0.125" zaxis="-0.615661475 -0.788010754 0"/>
      <site name="lidar_233" class="lidar_beam" pos="0 0 0.125" zaxis="-0.601815023 -0.798635510 0"/>
      <site name="lidar_234" class="lidar_beam" pos="0 0 0.125" zaxis="-0.587785252 -0.809016994 0"/>
      <site name="lidar_235" class="lidar_beam" pos="0 0 0.125" zaxis="-0.573576436 -0.819152044 0"/>
      <site name="lidar_236" class="lidar_beam" pos="0 0 0.125" zaxis="-0.559192903 -0.829037573 0"/>
      <site name="lidar_237" class="lidar_beam" pos="0 0 0.125" zaxis="-0.544639035 -0.838670568 0"/>
      <site name="lidar_238" class="lidar_beam" pos="0 0 0.125" zaxis="-0.529919264 -0.848048096 0"/>
      <site name="lidar_239" class="lidar_beam" pos="0 0 0.125" zaxis="-0.515038075 -0.857167301 0"/>
      <site name="lidar_240" class="lidar_beam" pos="0 0 0.125" zaxis="-0.500000000 -0.866025404 0"/>
      <site name="lidar_241" class="lidar_beam" pos="0 0 0.125" zaxis="-0.484809620 -0.874619707 0"/>
      <site name="lidar_242" class="lidar_beam" pos="0 0 0.125" zaxis="-0.469471563 -0.882947593 0"/>
      <site name="lidar_243" class="lidar_beam" pos="0 0 0.125" zaxis="-0.453990500 -0.891006524 0"/>
      <site name="lidar_244" class="lidar_beam" pos="0 0 0.125" zaxis="-0.438371147 -0.898794046 0"/>
      <site name="lidar_245" class="lidar_beam" pos="0 0 0.125" zaxis="-0.422618262 -0.906307787 0"/>
      <site name="lidar_246" class="lidar_beam" pos="0 0 0.125" zaxis="-0.406736643 -0.913545458 0"/>
      <site name="lidar_247" class="lidar_beam" pos="0 0 0.125" zaxis="-0.390731128 -0.920504853 0"/>
      <site name="lidar_248" class="lidar_beam" pos="0 0 0.125" zaxis="-0.374606593 -0.927183855 0"/>
      <site name="lidar_249" class="lidar_beam" pos="0 0 0.125" zaxis="-0.358367950 -0.933580426 0"/>
      <site name="lidar_250" class="lidar_beam" pos="0 0 0.125" zaxis="-0.342020143 -0.939692621 0"/>
      <site name="lidar_251" class="lidar_beam" pos="0 0 0.125" zaxis="-0.325568154 -0.945518576 0"/>
      <site name="lidar_252" class="lidar_beam" pos="0 0 0.125" zaxis="-0.309016994 -0.951056516 0"/>
      <site name="lidar_253" class="lidar_beam" pos="0 0 0.125" zaxis="-0.292371705 -0.956304756 0"/>
      <site name="lidar_254" class="lidar_beam" pos="0 0 0.125" zaxis="-0.275637356 -0.961261696 0"/>
      <site name="lidar_255" class="lidar_beam" pos="0 0 0.125" zaxis="-0.258819045 -0.965925826 0"/>
      <site name="lidar_256" class="lidar_beam" pos="0 0 0.125" zaxis="-0.241921896 -0.970295726 0"/>
      <site name="lidar_257" class="lidar_beam" pos="0 0 0.125" zaxis="-0.224951054 -0.974370065 0"/>
      <site name="lidar_258" class="lidar_beam" pos="0 0 0.125" zaxis="-0.207911691 -0.978147601 0"/>
      <site name="lidar_259" class="lidar_beam" pos="0 0 0.125" zaxis="-0.190808995 -0.981627183 0"/>
      <site name="lidar_260" class="lidar_beam" pos="0 0 0.125" zaxis="-0.173648178 -0.984807753 0"/>
      <site name="lidar_261" class="lidar_beam" pos="0 0 0.125" zaxis="-0.156434465 -0.987688341 0"/>
      <site name="lidar_262" class="lidar_beam" pos="0 0 0.125" zaxis="-0.139173101 -0.990268069 0"/>
      <site name="lidar_263" class="lidar_beam" pos="0 0 0.125" zaxis="-0.121869343 -0.992546152 0"/>
      <site name="lidar_264" class="lidar_beam" pos="0 0 0.125" zaxis="-0.104528463 -0.994521895 0"/>
      <site name="lidar_265" class="lidar_beam" pos="0 0 0.125" zaxis="-0.087155743 -0.996194698 0"/>
      <site name="lidar_266" class="lidar_beam" pos="0 0 0.125" zaxis="-0.069756474 -0.997564050 0"/>
      <site name="lidar_267" class="lidar_beam" pos="0 0 0.125" zaxis="-0.052335956 -0.998629535 0"/>
      <site name="lidar_268" class="lidar_beam" pos="0 0 0.125" zaxis="-0.034899497 -0.999390827 0"/>
      <site name="lidar_269" class="lidar_beam" pos="0 0 0.125" zaxis="-0.017452406 -0.999847695 0"/>
      <site name="lidar_270" class="lidar_beam" pos="0 0 0.125" zaxis="-0.000000000 -1.000000000 0"/>
      <site name="lidar_271" class="lidar_beam" pos="0 0 0.125" zaxis="0.017452406 -0.999847695 0"/>
      <site name="lidar_272" class="lidar_beam" pos="0 0 0.125" zaxis="0.034899497 -0.999390827 0"/>
      <site name="lidar_273" class="lidar_beam" pos="0 0 0.125" zaxis="0.052335956 -0.998629535 0"/>
      <site name="lidar_274" class="lidar_beam" pos="0 0 0.125" zaxis="0.069756474 -0.997564050 0"/>
      <site name="lidar_275" class="lidar_beam" pos="0 0 0.125" zaxis="0.087155743 -0.996194698 0"/>
      <site name="lidar_276" class="lidar_beam" pos="0 0 0.125" zaxis="0.104528463 -0.994521895 0"/>
      <site name="lidar_277" class="lidar_beam" pos="0 0 0.125" zaxis="0.121869343 -0.992546152 0"/>
      <site name="lidar_278" class="lidar_beam" pos="0 0 0.125" zaxis="0.139173101 -0.990268069 0"/>
      <site name="lidar_279" class="lidar_beam" pos="0 0 0.125" zaxis="0.156434465 -0.987688341 0"/>
      <site name="lidar_280" class="lidar_beam" pos="0 0 0.125" zaxis="0.173648178 -0.984807753 0"/>
      <site name="lidar_281" class="lidar_beam" pos="0 0 0.125" zaxis="0.190808995 -0.981627183 0"/>
      <site name="lidar_282" class="lidar_beam" pos="0 0 0.125" zaxis="0.207911691 -0.978147601 0"/>
      <site name="lidar_283" class="lidar_beam" pos="0 0 0.125" zaxis="0.224951054 -0.974370065 0"/>
      <site name="lidar_284" class="lidar_beam" pos="0 0 0.125" zaxis="0.241921896 -0.970295726 0"/>
      <site name="lidar_285" class="lidar_beam" pos="0 0 0.125" zaxis="0.258819045 -0.965925826 0"/>
      <site name="lidar_286" class="lidar_beam" pos="0 0 0.125" zaxis="0.275637356 -0.961261696 0"/>
      <site name="lidar_287" class="lidar_beam" pos="0 0 0.125" zaxis="0.292371705 -0.956304756 0"/>
      <site name="lidar_288" class="lidar_beam" pos="0 0 0.125" zaxis="0.309016994 -0.951056516 0"/>
      <site name="lidar_289" class="lidar_beam" pos="0 0 0.125" zaxis="0.325568154 -0.945518576 0"/>
      <site name="lidar_290" class="lidar_beam" pos="0 0 0.125" zaxis="0.342020143 -0.939692621 0"/>
      <site name="lidar_291" class="lidar_beam" pos="0 0 0.125" zaxis="0.358367950 -0.933580426 0"/>
      <site name="lidar_292" class="lidar_beam" pos="0 0 0.125" zaxis="0.374606593 -0.927183855 0"/>
      <site name="lidar_293" class="lidar_beam" pos="0 0 0.125" zaxis="0.390731128 -0.920504853 0"/>
      <site name="lidar_294" class="lidar_beam" pos="0 0 0.125" zaxis="0.406736643 -0.913545458 0"/>
      <site name="lidar_295" class="lidar_beam" pos="0 0 0.125" zaxis="0.422618262 -0.906307787 0"/>
      <site name="lidar_296" class="lidar_beam" pos="0 0 0.125" zaxis="0.438371147 -0.898794046 0"/>
      <site name="lidar_297" class="lidar_beam" pos="0 0 0.125" zaxis="0.453990500 -0.891006524 0"/>
      <site name="lidar_298" class="lidar_beam" pos="0 0 0.125" zaxis="0.469471563 -0.882947593 0"/>
      <site name="lidar_299" class="lidar_beam" pos="0 0 0.125" zaxis="0.484809620 -0.874619707 0"/>
      <site name="lidar_300" class="lidar_beam" pos="0 0 0.125" zaxis="0.500000000 -0.866025404 0"/>
      <site name="lidar_301" class="lidar_beam" pos="0 0 0.125" zaxis="0.515038075 -0.857167301 0"/>
      <site name="lidar_302" class="lidar_beam" pos="0 0 0.125" zaxis="0.529919264 -0.848048096 0"/>
      <site name="lidar_303" class="lidar_beam" pos="0 0 0.125" zaxis="0.544639035 -0.838670568 0"/>
      <site name="lidar_304" class="lidar_beam" pos="0 0 0.125" zaxis="0.559192903 -0.829037573 0"/>
      <site name="lidar_305" class="lidar_beam" pos="0 0 0.125" zaxis="0.573576436 -0.819152044 0"/>
      <site name="lidar_306" class="lidar_beam" pos="0 0 0.125" zaxis="0.587785252 -0.809016994 0"/>
      <site name="lidar_307" class="lidar_beam" pos="0 0 0.125" zaxis="0.601815023 -0.798635510 0"/>
      <site name="lidar_308" class="lidar_beam" pos="0 0 0.125" zaxis="0.615661475 -0.788010754 0"/>
      <site name="lidar_309" class="lidar_beam" pos="0 0 0.125" zaxis="0.629320391 -0.777145961 0"/>
      <site name="lidar_310" class="lidar_beam" pos="0 0 0.125" zaxis="0.642787610 -0.766044443 0"/>
      <site name="lidar_311" class="lidar_beam" pos="0 0 0.125" zaxis="0.656059029 -0.754709580 0"/>
      <site name="lidar_312" class="lidar_beam" pos="0 0 0.125" zaxis="0.669130606 -0.743144825 0"/>
      <site name="lidar_313" class="lidar_beam" pos="0 0 0.125" zaxis="0.681998360 -0.731353702 0"/>
      <site name="lidar_314" class="lidar_beam" pos="0 0 0.125" zaxis="0.694658370 -0.719339800 0"/>
      <site name="lidar_315" class="lidar_beam" pos="0 0 0.125" zaxis="0.707106781 -0.707106781 0"/>
      <site name="lidar_316" class="lidar_beam" pos="0 0 0.125" zaxis="0.719339800 -0.694658370 0"/>
      <site name="lidar_317" class="lidar_beam" pos="0 0 0.125" zaxis="0.731353702 -0.681998360 0"/>
      <site name="lidar_318" class="lidar_beam" pos="0 0 0.125" zaxis="0.743144825 -0.669130606 0"/>
      <site name="lidar_319" class="lidar_beam" pos="0 0 0.125" zaxis="0.754709580 -0.656059029 0"/>
      <site name="lidar_320" class="lidar_beam" pos="0 0 0.125" zaxis="0.766044443 -0.642787610 0"/>
      <site name="lidar_321" class="lidar_beam" pos="0 0 0.125" zaxis="0.777145961 -0.629320391 0"/>
      <site name="lidar_322" class="lidar_beam" pos="0 0 0.125" zaxis="0.788010754 -0.615661475 0"/>
      <site name="lidar_323" class="lidar_beam" pos="0 0 0.125" zaxis="0.798635510 -0.601815023 0"/>
      <site name="lidar_324" class="lidar_beam" pos="0 0 0.125" zaxis="0.809016994 -0.587785252 0"/>
      <site name="lidar_325" class="lidar_beam" pos="0 0 0.125" zaxis="0.819152044 -0.573576436 0"/>
      <site name="lidar_326" class="lidar_beam" pos="0 0 0.125" zaxis="0.829037573 -0.559192903 0"/>
      <site name="lidar_327" class="lidar_beam" pos="0 0 0.125" zaxis="0.838670568 -0.544639035 0"/>
      <site name="lidar_328" class="lidar_beam" pos="0 0 0.125" zaxis="0.848048096 -0.529919264 0"/>
      <site name="lidar_329" class="lidar_beam" pos="0 0 0.125" zaxis="0.857167301 -0.515038075 0"/>
      <site name="lidar_330" class="lidar_beam" pos="0 0 0.125" zaxis="0.866025404 -0.500000000 0"/>
      <site name="lidar_331" class="lidar_beam" pos="0 0 0.125" zaxis="0.874619707 -0.484809620 0"/>
      <site name="lidar_332" class="lidar_beam" pos="0 0 0.125" zaxis="0.882947593 -0.469471563 0"/>
      <site name="lidar_333" class="lidar_beam" pos="0 0 0.125" zaxis="0.891006524 -0.453990500 0"/>
      <site name="lidar_334" class="lidar_beam" pos="0 0 0.125" zaxis="0.898794046 -0.438371147 0"/>
      <site name="lidar_335" class="lidar_beam" pos="0 0 0.125" zaxis="0.906307787 -0.422618262 0"/>
      <site name="lidar_336" class="lidar_beam" pos="0 0 0.125" zaxis="0.913545458 -0.406736643 0"/>
      <site name="lidar_337" class="lidar_beam" pos="0 0 0.125" zaxis="0.920504853 -0.390731128 0"/>
      <site name="lidar_338" class="lidar_beam" pos="0 0 0.125" zaxis="0.927183855 -0.374606593 0"/>
      <site name="lidar_339" class="lidar_beam" pos="0 0 0.125" zaxis="0.933580426 -0.358367950 0"/>
      <site name="lidar_340" class="lidar_beam" pos="0 0 0.125" zaxis="0.939692621 -0.342020143 0"/>
      <site name="lidar_341" class="lidar_beam" pos="0 0 0.125" zaxis="0.945518576 -0.325568154 0"/>
      <site name="lidar_342" class="lidar_beam" pos="0 0 0.125" zaxis="0.951056516 -0.309016994 0"/>
      <site name="lidar_343" class="lidar_beam" pos="0 0 0.125" zaxis="0.956304756 -0.292371705 0"/>
      <site name="lidar_344" class="lidar_beam" pos="0 0 0.125" zaxis="0.961261696 -0.275637356 0"/>
      <site name="lidar_345" class="lidar_beam" pos="0 0 0.125" zaxis="0.965925826 -0.258819045 0"/>
      <site name="lidar_346" class="lidar_beam" pos="0 0 0.125" zaxis="0.970295726 -0.241921896 0"/>
      <site name="lidar_347" class="lidar_beam" pos="0 0 0.125" zaxis="0.974370065 -0.224951054 0"/>
      <site name="lidar_348" class="lidar_beam" pos="0 0 0.125" zaxis="0.978147601 -0.207911691 0"/>
      <site name="lidar_349" class="lidar_beam" pos="0 0 0.125" zaxis="0.981627183 -0.190808995 0"/>
      <site name="lidar_350" class="lidar_beam" pos="0 0 0.125" zaxis="0.984807753 -0.173648178 0"/>
      <site name="lidar_351" class="lidar_beam" pos="0 0 0.125" zaxis="0.987688341 -0.156434465 0"/>
      <site name="lidar_352" class="lidar_beam" pos="0 0 0.125" zaxis="0.990268069 -0.139173101 0"/>
      <site name="lidar_353" class="lidar_beam" pos="0 0 0.125" zaxis="0.992546152 -0.121869343 0"/>
      <site name="lidar_354" class="lidar_beam" pos="0 0 0.125" zaxis="0.994521895 -0.104528463 0"/>
      <site name="lidar_355" class="lidar_beam" pos="0 0 0.125" zaxis="0.996194698 -0.087155743 0"/>
      <site name="lidar_356" class="lidar_beam" pos="0 0 0.125" zaxis="0.997564050 -0.069756474 0"/>
      <site name="lidar_357" class="lidar_beam" pos="0 0 0.125" zaxis="0.998629535 -0.052335956 0"/>
      <site name="lidar_358" class="lidar_beam" pos="0 0 0.125" zaxis="0.999390827 -0.034899497 0"/>
      <site name="lidar_359" class="lidar_beam" pos="0 0 0.125" zaxis="0.999847695 -0.017452406 0"/>
      <!-- lidar:end -->
    </body>
  </worldbody>

  <actuator>
    <velocity name="left_wheel" class="wheel_motor" joint="left_wheel"/>
    <velocity name="right_wheel" class="wheel_motor" joint="right_wheel"/>
  </actuator>

  <sensor>
    <!-- Wheel encoders (odometry) and a bumper: any chassis contact, floor excluded by collision bits. -->
    <jointvel name="left_wheel_vel" joint="left_wheel"/>
    <jointvel name="right_wheel_vel" joint="right_wheel"/>
    <contact name="bumper" geom1="chassis" data="found" num="1"/>
    <!-- lidar-sensors:begin -->
    <rangefinder name="lidar_000" site="lidar_000" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_001" site="lidar_001" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_002" site="lidar_002" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_003" site="lidar_003" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_004" site="lidar_004" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_005" site="lidar_005" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_006" site="lidar_006" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_007" site="lidar_007" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_008" site="lidar_008" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_009" site="lidar_009" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_010" site="lidar_010" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_011" site="lidar_011" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_012" site="lidar_012" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_013" site="lidar_013" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_014" site="lidar_014" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_015" site="lidar_015" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_016" site="lidar_016" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_017" site="lidar_017" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_018" site="lidar_018" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_019" site="lidar_019" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_020" site="lidar_020" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_021" site="lidar_021" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_022" site="lidar_022" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_023" site="lidar_023" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_024" site="lidar_024" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_025" site="lidar_025" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_026" site="lidar_026" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_027" site="lidar_027" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_028" site="lidar_028" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_029" site="lidar_029" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_030" site="lidar_030" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_031" site="lidar_031" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_032" site="lidar_032" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_033" site="lidar_033" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_034" site="lidar_034" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_035" site="lidar_035" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_036" site="lidar_036" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_037" site="lidar_037" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_038" site="lidar_038" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_039" site="lidar_039" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_040" site="lidar_040" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_041" site="lidar_041" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_042" site="lidar_042" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_043" site="lidar_043" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_044" site="lidar_044" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_045" site="lidar_045" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_046" site="lidar_046" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_047" site="lidar_047" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_048" site="lidar_048" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_049" site="lidar_049" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_050" site="lidar_050" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_051" site="lidar_051" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_052" site="lidar_052" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_053" site="lidar_053" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_054" site="lidar_054" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_055" site="lidar_055" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_056" site="lidar_056" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_057" site="lidar_057" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_058" site="lidar_058" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_059" site="lidar_059" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_060" site="lidar_060" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_061" site="lidar_061" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_062" site="lidar_062" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_063" site="lidar_063" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_064" site="lidar_064" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_065" site="lidar_065" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_066" site="lidar_066" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_067" site="lidar_067" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_068" site="lidar_068" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_069" site="lidar_069" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_070" site="lidar_070" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_071" site="lidar_071" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_072" site="lidar_072" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_073" site="lidar_073" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_074" site="lidar_074" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_075" site="lidar_075" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_076" site="lidar_076" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_077" site="lidar_077" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_078" site="lidar_078" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_079" site="lidar_079" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_080" site="lidar_080" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_081" site="lidar_081" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_082" site="lidar_082" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_083" site="lidar_083" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_084" site="lidar_084" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_085" site="lidar_085" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_086" site="lidar_086" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_087" site="lidar_087" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_088" site="lidar_088" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_089" site="lidar_089" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_090" site="lidar_090" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_091" site="lidar_091" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_092" site="lidar_092" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_093" site="lidar_093" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_094" site="lidar_094" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_095" site="lidar_095" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_096" site="lidar_096" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_097" site="lidar_097" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_098" site="lidar_098" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_099" site="lidar_099" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_100" site="lidar_100" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_101" site="lidar_101" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_102" site="lidar_102" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_103" site="lidar_103" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_104" site="lidar_104" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_105" site="lidar_105" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_106" site="lidar_106" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_107" site="lidar_107" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_108" site="lidar_108" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_109" site="lidar_109" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_110" site="lidar_110" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_111" site="lidar_111" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_112" site="lidar_112" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_113" site="lidar_113" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_114" site="lidar_114" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_115" site="lidar_115" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_116" site="lidar_116" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_117" site="lidar_117" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_118" site="lidar_118" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_119" site="lidar_119" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_120" site="lidar_120" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_121" site="lidar_121" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_122" site="lidar_122" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_123" site="lidar_123" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_124" site="lidar_124" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_125" site="lidar_125" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_126" site="lidar_126" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_127" site="lidar_127" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_128" site="lidar_128" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_129" site="lidar_129" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_130" site="lidar_130" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_131" site="lidar_131" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_132" site="lidar_132" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_133" site="lidar_133" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_134" site="lidar_134" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_135" site="lidar_135" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_136" site="lidar_136" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_137" site="lidar_137" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_138" site="lidar_138" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_139" site="lidar_139" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_140" site="lidar_140" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_141" site="lidar_141" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_142" site="lidar_142" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_143" site="lidar_143" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_144" site="lidar_144" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_145" site="lidar_145" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_146" site="lidar_146" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_147" site="lidar_147" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_148" site="lidar_148" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_149" site="lidar_149" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_150" site="lidar_150" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_151" site="lidar_151" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_152" site="lidar_152" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_153" site="lidar_153" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_154" site="lidar_154" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_155" site="lidar_155" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_156" site="lidar_156" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_157" site="lidar_157" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_158" site="lidar_158" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_159" site="lidar_159" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_160" site="lidar_160" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_161" site="lidar_161" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_162" site="lidar_162" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_163" site="lidar_163" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_164" site="lidar_164" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_165" site="lidar_165" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_166" site="lidar_166" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_167" site="lidar_167" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_168" site="lidar_168" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_169" site="lidar_169" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_170" site="lidar_170" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_171" site="lidar_171" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_172" site="lidar_172" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_173" site="lidar_173" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_174" site="lidar_174" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_175" site="lidar_175" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_176" site="lidar_176" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_177" site="lidar_177" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_178" site="lidar_178" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_179" site="lidar_179" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_180" site="lidar_180" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_181" site="lidar_181" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_182" site="lidar_182" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_183" site="lidar_183" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_184" site="lidar_184" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_185" site="lidar_185" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_186" site="lidar_186" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_187" site="lidar_187" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_188" site="lidar_188" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_189" site="lidar_189" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_190" site="lidar_190" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_191" site="lidar_191" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_192" site="lidar_192" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_193" site="lidar_193" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_194" site="lidar_194" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_195" site="lidar_195" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_196" site="lidar_196" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_197" site="lidar_197" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_198" site="lidar_198" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_199" site="lidar_199" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_200" site="lidar_200" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_201" site="lidar_201" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_202" site="lidar_202" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_203" site="lidar_203" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_204" site="lidar_204" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_205" site="lidar_205" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_206" site="lidar_206" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_207" site="lidar_207" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_208" site="lidar_208" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_209" site="lidar_209" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_210" site="lidar_210" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_211" site="lidar_211" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_212" site="lidar_212" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_213" site="lidar_213" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_214" site="lidar_214" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_215" site="lidar_215" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_216" site="lidar_216" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_217" site="lidar_217" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_218" site="lidar_218" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_219" site="lidar_219" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_220" site="lidar_220" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_221" site="lidar_221" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_222" site="lidar_222" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_223" site="lidar_223" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_224" site="lidar_224" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_225" site="lidar_225" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_226" site="lidar_226" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_227" site="lidar_227" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_228" site="lidar_228" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_229" site="lidar_229" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_230" site="lidar_230" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_231" site="lidar_231" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_232" site="lidar_232" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_233" site="lidar_233" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_234" site="lidar_234" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_235" site="lidar_235" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_236" site="lidar_236" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_237" site="lidar_237" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_238" site="lidar_238" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_239" site="lidar_239" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_240" site="lidar_240" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_241" site="lidar_241" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_242" site="lidar_242" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_243" site="lidar_243" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_244" site="lidar_244" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_245" site="lidar_245" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_246" site="lidar_246" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_247" site="lidar_247" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_248" site="lidar_248" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_249" site="lidar_249" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_250" site="lidar_250" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_251" site="lidar_251" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_252" site="lidar_252" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_253" site="lidar_253" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_254" site="lidar_254" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_255" site="lidar_255" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_256" site="lidar_256" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_257" site="lidar_257" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_258" site="lidar_258" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_259" site="lidar_259" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_260" site="lidar_260" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_261" site="lidar_261" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_262" site="lidar_262" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_263" site="lidar_263" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_264" site="lidar_264" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_265" site="lidar_265" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_266" site="lidar_266" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_267" site="lidar_267" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_268" site="lidar_268" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_269" site="lidar_269" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_270" site="lidar_270" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_271" site="lidar_271" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_272" site="lidar_272" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_273" site="lidar_273" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_274" site="lidar_274" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_275" site="lidar_275" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_276" site="lidar_276" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_277" site="lidar_277" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_278" site="lidar_278" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_279" site="lidar_279" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_280" site="lidar_280" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_281" site="lidar_281" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_282" site="lidar_282" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_283" site="lidar_283" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_284" site="lidar_284" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_285" site="lidar_285" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_286" site="lidar_286" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_287" site="lidar_287" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_288" site="lidar_288" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_289" site="lidar_289" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_290" site="lidar_290" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_291" site="lidar_291" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_292" site="lidar_292" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_293" site="lidar_293" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_294" site="lidar_294" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_295" site="lidar_295" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_296" site="lidar_296" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_297" site="lidar_297" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_298" site="lidar_298" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_299" site="lidar_299" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_300" site="lidar_300" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_301" site="lidar_301" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_302" site="lidar_302" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_303" site="lidar_303" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_304" site="lidar_304" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_305" site="lidar_305" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_306" site="lidar_306" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_307" site="lidar_307" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_308" site="lidar_308" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_309" site="lidar_309" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_310" site="lidar_310" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_311" site="lidar_311" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_312" site="lidar_312" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_313" site="lidar_313" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_314" site="lidar_314" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_315" site="lidar_315" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_316" site="lidar_316" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_317" site="lidar_317" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_318" site="lidar_318" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_319" site="lidar_319" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_320" site="lidar_320" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_321" site="lidar_321" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_322" site="lidar_322" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_323" site="lidar_323" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_324" site="lidar_324" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_325" site="lidar_325" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_326" site="lidar_326" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_327" site="lidar_327" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_328" site="lidar_328" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_329" site="lidar_329" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_330" site="lidar_330" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_331" site="lidar_331" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_332" site="lidar_332" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_333" site="lidar_333" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_334" site="lidar_334" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_335" site="lidar_335" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_336" site="lidar_336" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_337" site="lidar_337" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_338" site="lidar_338" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_339" site="lidar_339" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_340" site="lidar_340" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_341" site="lidar_341" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_342" site="lidar_342" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_343" site="lidar_343" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_344" site="lidar_344" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_345" site="lidar_345" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_346" site="lidar_346" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_347" site="lidar_347" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_348" site="lidar_348" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_349" site="lidar_349" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_350" site="lidar_350" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_351" site="lidar_351" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_352" site="lidar_352" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_353" site="lidar_353" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_354" site="lidar_354" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_355" site="lidar_355" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_356" site="lidar_356" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_357" site="lidar_357" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_358" site="lidar_358" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <rangefinder name="lidar_359" site="lidar_359" cutoff="12" nsample="1" interval="0.1 -0.005"/>
    <!-- lidar-sensors:end -->
  </sensor>

  <keyframe>
    <key name="home" qpos="0 0 0.075 1 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
