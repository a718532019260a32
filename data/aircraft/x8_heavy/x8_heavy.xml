<?xml version="1.0"?>
<!--
  Skywalker X8 flying wing for JSBSim, written for p15035_autopilot from published data.

  Sources of the numbers below:
    [G]  K. Gryte, R. Hann, M. Alam, J. Rohac, T. A. Johansen, T. I. Fossen, "Aerodynamic
         modeling of the Skywalker X8 fixed-wing unmanned aerial vehicle", International
         Conference on Unmanned Aircraft Systems (ICUAS), Dallas, 2018. The coefficient
         values are those the authors published with the paper as x8_param.mat (the
         paper's model; their notes: C_n,r is 6 x the XFLR value to account for the
         winglets, C_m,0, C_m,alpha, C_m,delta_e adjusted to flight experience, the
         inertia from rough initial tests).
    [BM] R. W. Beard, T. W. McLain, "Small Unmanned Aircraft: Theory and Practice",
         Princeton University Press, 2012: the propeller model that [G] adopt (discharge
         velocity form) and the non-dimensional rates p b/(2Va), q c/(2Va), r b/(2Va).
  Numbers that are in neither are marked ASSUMPTION with the reason. Values are written
  with the digits of [G]'s file, rounded to 6 significant digits.

  Model form ([G] Sec. III, as in their simulator):
    C_L = C_L0 + C_La alpha + C_Lq q^ + C_Lde de
    C_D = C_D0 + C_Da1 alpha + C_Da2 alpha^2 + C_Db1 beta + C_Db2 beta^2 + C_Dde de^2
    C_Y = C_Yb beta + C_Yp p^ + C_Yr r^ + C_Yda da
    C_l = C_lb beta + C_lp p^ + C_lr r^ + C_lda da
    C_m = C_m0 + C_ma alpha + C_mq q^ + C_mde de
    C_n = C_nb beta + C_np p^ + C_nr r^ + C_nda da
  Elevons: each surface positive trailing edge down. The virtual elevator and aileron of
  [G] are taken as de = (dL + dR)/2 = dA and da = (dL - dR)/2 = dD/2 (ASSUMPTION: the mean
  and half-difference, so a positive dD = dL - dR rolls right, C_l,da > 0).
-->
<fdm_config name="x8_heavy" version="2.0" release="ALPHA">

  <fileheader>
    <author>p15035_autopilot</author>
    <filecreationdate>2026-12-16</filecreationdate>
    <version>1.0</version>
    <description>Skywalker X8 two-elevon flying wing (Gryte et al., ICUAS 2018), heavier variant for p15035: mass +25 %, Ixx +40 %, roll-control derivative C_l,da -20 % (everything else as x8.xml)</description>
    <reference refID="G2018" author="K. Gryte, R. Hann, M. Alam, J. Rohac, T. A. Johansen, T. I. Fossen"
               title="Aerodynamic modeling of the Skywalker X8 fixed-wing unmanned aerial vehicle"
               date="2018"/>
  </fileheader>

  <metrics>
    <!-- [G]: S = 0.75 m^2, b = 2.1 m, c = 0.357143 m -->
    <wingarea unit="M2"> 0.75 </wingarea>
    <wingspan unit="M"> 2.1 </wingspan>
    <chord unit="M"> 0.357143 </chord>
    <htailarea unit="M2"> 0 </htailarea>
    <htailarm unit="M"> 0 </htailarm>
    <vtailarea unit="M2"> 0 </vtailarea>
    <vtailarm unit="M"> 0 </vtailarm>
    <!-- [G] give forces and moments about the CG (r_cg = 0): aerodynamic reference point,
         CG and the origin coincide. -->
    <location name="AERORP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
    <location name="EYEPOINT" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
    <location name="VRP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </metrics>

  <mass_balance negated_crossproduct_inertia="false">
    <!-- [G]: Jx = 1.229, Jy = 0.1702, Jz = 0.8808 kg m^2 (inertia tensor
         [[Jx, 0, -Jxz], [0, Jy, 0], [-Jxz, 0, Jz]]; negated_crossproduct_inertia="false"
         puts ixz into the tensor with a minus sign, as [G] do).
         Jxz: [G] list 0.9343 kg m^2 from "very rough initial tests". With it, this file's
         Dutch roll diverges open loop (oscillation period about 2 s, amplitude x1.6 per
         cycle, measured in JSBSim with the longitudinal hold on), so no open-loop-stable
         lateral model exists to identify. This file takes Jxz = 0 (ASSUMPTION: principal
         axes along the body axes, as for a thin symmetric wing). -->
    <ixx unit="KG*M2"> 1.7206 </ixx>  <!-- x8_heavy: 1.229 x 1.4 -->
    <iyy unit="KG*M2"> 0.1702 </iyy>
    <izz unit="KG*M2"> 0.8808 </izz>
    <ixz unit="KG*M2"> 0.0 </ixz>
    <!-- [G]: m = 3.364 kg -->
    <emptywt unit="KG"> 4.205 </emptywt>  <!-- x8_heavy: 3.364 x 1.25 -->
    <location name="CG" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  </mass_balance>

  <!-- Belly and wing-tip skids so that JSBSim has contact points; the flight stops at an
       altitude envelope long before touching. Stiffness and damping: ASSUMPTION (any
       value that holds 3.4 kg above ground). -->
  <ground_reactions>
    <contact type="STRUCTURE" name="NOSE">
      <location unit="M"> <x> -0.3 </x> <y> 0 </y> <z> 0.05 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 1000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 100 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="LEFT_TIP">
      <location unit="M"> <x> 0.3 </x> <y> -1.05 </y> <z> 0.02 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 1000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 100 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="RIGHT_TIP">
      <location unit="M"> <x> 0.3 </x> <y> 1.05 </y> <z> 0.02 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <spring_coeff unit="N/M"> 1000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 100 </damping_coeff>
    </contact>
  </ground_reactions>

  <!-- Electric propulsion, the model [G] adopt from [BM]: discharge velocity
       Vd = Va + delta_t (k_motor - Va), thrust F = 1/2 rho S_prop C_prop Vd (Vd - Va)
       along body x, with [G]: S_prop = 0.101788 m^2, C_prop = 1, k_motor = 40 m/s and
       no propeller torque (k_T_P = 0). English units inside JSBSim:
       rho [slug/ft^3] * S [ft^2] * V^2 [ft^2/s^2] = lbf; 1 m^2 = 10.7639 ft^2,
       1 m/s = 3.28084 ft/s. -->
  <propulsion/>
  <external_reactions>
    <property>fcs/throttle-cmd-norm</property>
    <force name="electric-motor" frame="BODY" unit="LBS">
      <function>
        <product>
          <value> 0.5 </value>
          <property> atmosphere/rho-slugs_ft3 </property>
          <value> 0.101788 </value>  <!-- S_prop [m^2], [G] -->
          <value> 10.7639 </value>   <!-- m^2 -> ft^2 -->
          <value> 1.0 </value>       <!-- C_prop, [G] -->
          <property> propulsion/x8/discharge-fps </property>
          <difference>
            <property> propulsion/x8/discharge-fps </property>
            <property> velocities/vt-fps </property>
          </difference>
        </product>
      </function>
      <location unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
      <direction> <x> 1 </x> <y> 0 </y> <z> 0 </z> </direction>
    </force>
  </external_reactions>

  <flight_control name="x8-fcs">
    <!-- Inputs written by the simulator each FDM step: fcs/left-elevon-cmd-rad and
         fcs/right-elevon-cmd-rad (after the mixer dL = dA + dD/2, dR = dA - dD/2) and
         fcs/throttle-cmd-norm in 0..1. -->
    <property>fcs/left-elevon-cmd-rad</property>
    <property>fcs/right-elevon-cmd-rad</property>
    <channel name="elevons">
      <!-- Each elevon is its own servo. Rate limit 3.49 rad/s (200 deg/s) and travel
           +-0.4363 rad (+-25 deg): ASSUMPTION ([G] give neither), slower than the
           0.1-0.2 s per 60 deg of common hobby servos, within usual elevon travel. -->
      <actuator name="fcs/left-elevon-actuator">
        <input> fcs/left-elevon-cmd-rad </input>
        <rate_limit> 3.49 </rate_limit>
        <clipto> <min> -0.4363 </min> <max> 0.4363 </max> </clipto>
        <output> fcs/left-elevon-pos-rad </output>
      </actuator>
      <actuator name="fcs/right-elevon-actuator">
        <input> fcs/right-elevon-cmd-rad </input>
        <rate_limit> 3.49 </rate_limit>
        <clipto> <min> -0.4363 </min> <max> 0.4363 </max> </clipto>
        <output> fcs/right-elevon-pos-rad </output>
      </actuator>
      <!-- Virtual elevator and aileron (see the header): de = (dL + dR)/2, da = (dL - dR)/2. -->
      <fcs_function name="fcs/delta-e-rad">
        <function>
          <product> <value> 0.5 </value>
            <sum> <property> fcs/left-elevon-pos-rad </property>
                  <property> fcs/right-elevon-pos-rad </property> </sum>
          </product>
        </function>
      </fcs_function>
      <fcs_function name="fcs/delta-a-rad">
        <function>
          <product> <value> 0.5 </value>
            <difference> <property> fcs/left-elevon-pos-rad </property>
                         <property> fcs/right-elevon-pos-rad </property> </difference>
          </product>
        </function>
      </fcs_function>
      <!-- The motor follows the throttle command (no motor dynamics in the [BM] model). -->
      <pure_gain name="fcs/throttle-pos-norm">
        <input> fcs/throttle-cmd-norm </input>
        <gain> 1.0 </gain>
        <clipto> <min> 0 </min> <max> 1 </max> </clipto>
      </pure_gain>
      <!-- Discharge velocity Vd = Va + delta_t (k_motor - Va), k_motor = 40 m/s [G]. -->
      <fcs_function name="propulsion/x8/discharge-fps">
        <function>
          <sum>
            <property> velocities/vt-fps </property>
            <product>
              <property> fcs/throttle-pos-norm </property>
              <difference>
                <product> <value> 40.0 </value> <value> 3.28084 </value> </product>
                <property> velocities/vt-fps </property>
              </difference>
            </product>
          </sum>
        </function>
      </fcs_function>
    </channel>
  </flight_control>

  <aerodynamics>
    <axis name="LIFT">
      <function name="aero/force/lift">
        <description>[G]: C_L0 = 0.0867356, C_L,alpha = 4.02033 /rad, C_L,q = 3.87,
          C_L,de = 0.278074 /rad</description>
        <product>
          <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
          <sum>
            <value> 0.0867356 </value>
            <product> <value> 4.02033 </value> <property> aero/alpha-rad </property> </product>
            <product> <value> 3.87 </value> <property> aero/ci2vel </property>
                      <property> velocities/q-aero-rad_sec </property> </product>
            <product> <value> 0.278074 </value> <property> fcs/delta-e-rad </property> </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="DRAG">
      <function name="aero/force/drag">
        <description>[G]: C_D0 = 0.0197000, C_D,alpha1 = 0.0790915, C_D,alpha2 = 1.05547,
          C_D,beta1 = -0.00584298, C_D,beta2 = 0.147812, C_D,q = 0,
          C_D,de = 0.0633474 (on de^2)</description>
        <product>
          <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
          <sum>
            <value> 0.0197000 </value>
            <product> <value> 0.0790915 </value> <property> aero/alpha-rad </property> </product>
            <product> <value> 1.05547 </value>
              <pow> <property> aero/alpha-rad </property> <value> 2 </value> </pow> </product>
            <product> <value> -0.00584298 </value> <property> aero/beta-rad </property> </product>
            <product> <value> 0.147812 </value>
              <pow> <property> aero/beta-rad </property> <value> 2 </value> </pow> </product>
            <product> <value> 0.0633474 </value>
              <pow> <property> fcs/delta-e-rad </property> <value> 2 </value> </pow> </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="SIDE">
      <function name="aero/force/side">
        <description>[G]: C_Y0 = 0, C_Y,beta = -0.223872, C_Y,p = -0.137355,
          C_Y,r = 0.0838688, C_Y,da = 0.0432764</description>
        <product>
          <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
          <sum>
            <product> <value> -0.223872 </value> <property> aero/beta-rad </property> </product>
            <product> <value> -0.137355 </value> <property> aero/bi2vel </property>
                      <property> velocities/p-aero-rad_sec </property> </product>
            <product> <value> 0.0838688 </value> <property> aero/bi2vel </property>
                      <property> velocities/r-aero-rad_sec </property> </product>
            <product> <value> 0.0432764 </value> <property> fcs/delta-a-rad </property> </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="ROLL">
      <function name="aero/moment/roll">
        <description>[G]: C_l0 = 0, C_l,beta = -0.0848963, C_l,p = -0.404198,
          C_l,r = 0.0555206, C_l,da = 0.120188; x8_heavy: C_l,da x 0.8 = 0.0961504</description>
        <product>
          <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <sum>
            <product> <value> -0.0848963 </value> <property> aero/beta-rad </property> </product>
            <product> <value> -0.404198 </value> <property> aero/bi2vel </property>
                      <property> velocities/p-aero-rad_sec </property> </product>
            <product> <value> 0.0555206 </value> <property> aero/bi2vel </property>
                      <property> velocities/r-aero-rad_sec </property> </product>
            <product> <value> 0.0961504 </value> <property> fcs/delta-a-rad </property> </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="PITCH">
      <function name="aero/moment/pitch">
        <description>[G]: C_m0 = 0.02275, C_m,alpha = -0.4629, C_m,q = -1.30124,
          C_m,de = -0.2292</description>
        <product>
          <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
          <property> metrics/cbarw-ft </property>
          <sum>
            <value> 0.02275 </value>
            <product> <value> -0.4629 </value> <property> aero/alpha-rad </property> </product>
            <product> <value> -1.30124 </value> <property> aero/ci2vel </property>
                      <property> velocities/q-aero-rad_sec </property> </product>
            <product> <value> -0.2292 </value> <property> fcs/delta-e-rad </property> </product>
          </sum>
        </product>
      </function>
    </axis>

    <axis name="YAW">
      <function name="aero/moment/yaw">
        <description>[G]: C_n0 = 0, C_n,beta = 0.0283, C_n,p = 0.00436551,
          C_n,r = -0.072, C_n,da = -0.00339</description>
        <product>
          <property> aero/qbar-psf </property> <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <sum>
            <product> <value> 0.0283 </value> <property> aero/beta-rad </property> </product>
            <product> <value> 0.00436551 </value> <property> aero/bi2vel </property>
                      <property> velocities/p-aero-rad_sec </property> </product>
            <product> <value> -0.072 </value> <property> aero/bi2vel </property>
                      <property> velocities/r-aero-rad_sec </property> </product>
            <product> <value> -0.00339 </value> <property> fcs/delta-a-rad </property> </product>
          </sum>
        </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>
