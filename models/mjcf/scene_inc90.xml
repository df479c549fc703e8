<mujoco model="hubo2plus_scene">
  <compiler angle="radian"/>

  <option integrator="implicitfast"/>

  <size nkey="1"/>

  <worldbody>
    <geom name="floor" size="5 5 0.05" type="plane" friction="0.4" rgba="0.6 0.65 0.6 1"/>
    <light name="sun" pos="0 0 4" type="directional"/>
    <body name="Body_Torso" pos="0 0 1.03504">
      <inertial pos="-0.012258 -0.002473 -0.048636" quat="0.414964 0.890714 -0.0880125 0.163361" mass="8.13288" diaginertia="0.1136 0.091856 0.0891319"/>
      <joint name="root" type="free"/>
      <geom name="Body_Torso_hull0" size="0.062 0.1579 0.12595" pos="0.058 0 -0.06055" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
      <geom name="Body_Torso_hull1" size="0.0745 0.1579 0.1261" pos="-0.0615 0 -0.0604" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
      <geom name="Body_Torso_neck" size="0.05 0.01" pos="0 0 0.06" type="capsule" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
      <body name="Body_Hip" pos="8e-06 -1.3e-05 -0.201256">
        <inertial pos="-0.01385 8e-06 -0.035461" quat="0.465654 0.469823 -0.530917 0.529679" mass="3.7039" diaginertia="0.023972 0.0194781 0.00988882"/>
        <joint name="TSY" range="-3.14158 3.14158" armature="0.3125" damping="0.1" axis="0 0 -1"/>
        <geom name="Body_Hip_hull" size="0.1111 0.14105 0.054" pos="-0.0066 5e-05 -0.0412" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
        <body name="Body_RHY" pos="0.000125 -0.0885 -0.076469">
          <inertial pos="0.034707 -3.7e-05 -0.072615" quat="0.365367 0.604626 0.606077 0.365521" mass="0.895438" diaginertia="0.00310357 0.00253947 0.00139786"/>
          <joint name="RHY" range="-1.5708 1.5708" armature="0.3125" damping="0.1"/>
          <geom name="Body_RHY_hull0" size="0.07535 0.027 0.02585" pos="0.00715 0 -0.02485" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
          <geom name="Body_RHY_hull1" size="0.08045 0.048 0.04415" pos="0.00615 0 -0.09485" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
          <body name="Body_RHR" pos="0.052 0 -0.091004">
            <inertial pos="-0.049748 -0.012531 -0.015644" quat="0.915329 0.33628 0.0916066 -0.201737" mass="2.09481" diaginertia="0.00444849 0.00405259 0.00291639"/>
            <joint name="RHR" range="-0.488692 0.488692" armature="1.27856" damping="0.1" axis="1 0 0"/>
            <geom name="Body_RHR_hull" size="0.0628 0.048 0.0816" pos="-0.0507 0 0.0005" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
            <body name="Body_RHP" pos="-0.052 -0.065575 0">
              <inertial pos="0.019505 0.059577 -0.175202" quat="0.998998 -0.0176755 0.00819062 -0.0402852" mass="3.05671" diaginertia="0.0320084 0.0296837 0.00905165"/>
              <joint name="RHP" range="-1.48353 1.6057" armature="0.2" damping="0.1" axis="0 1 0"/>
              <geom name="Body_RHP_thigh0" size="0.05535 0.07445 0.0258" pos="0.00385 0.06095 0.0258" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
              <geom name="Body_RHP_thigh1" size="0.0656 0.0756 0.03" pos="0.0141 0.0598 -0.03" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
              <geom name="Body_RHP_thigh2" size="0.0682 0.07655 0.03" pos="0.0221 0.05895 -0.09" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
              <geom name="Body_RHP_thigh3" size="0.0665 0.07545 0.04" pos="0.0268 0.06005 -0.16" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
              <geom name="Body_RHP_thigh4" size="0.0628 0.0731 0.03" pos="0.0305 0.0624 -0.23" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
              <geom name="Body_RHP_thigh5" size="0.0572 0.07095 0.03575" pos="0.0058 0.06455 -0.29575" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
              <body name="Body_RKP" pos="0 0.044501 -0.280007">
                <inertial pos="0.012825 0.007276 -0.171431" quat="0.99532 -0.0892604 0.0361896 -0.00780236" mass="1.96091" diaginertia="0.0252688 0.0231257 0.0057683"/>
                <joint name="RKP" range="-0.069813 2.60054" armature="0.128" damping="0.1" axis="0 1 0"/>
                <geom name="Body_RKP_shin0" size="0.05535 0.05755 0.0257" pos="0.00395 0.02535 0.0257" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <geom name="Body_RKP_shin1" size="0.06405 0.0708 0.03" pos="0.01265 0.0201 -0.03" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <geom name="Body_RKP_shin2" size="0.05775 0.0729 0.03" pos="0.02545 0.0181 -0.09" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <geom name="Body_RKP_shin3" size="0.0641 0.07645 0.04" pos="0.0167 0.01455 -0.16" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <geom name="Body_RKP_shin4" size="0.058 0.07645 0.03" pos="0.0085 0.01455 -0.23" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <geom name="Body_RKP_shin5" size="0.04715 0.0744 0.0329" pos="-0.00115 0.0166 -0.2929" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <body name="Body_RAP" pos="0 -0.024755 -0.279942">
                  <inertial pos="0.01987 0.045969 0.011507" quat="0.398379 0.546725 0.66368 0.319241" mass="1.77219" diaginertia="0.00359577 0.00323339 0.00229257"/>
                  <joint name="RAP" range="-1.29154 1.69297" armature="0.3125" damping="0.1" axis="0 1 0"/>
                  <geom name="Body_RAP_hull" size="0.07 0.048 0.06985" pos="0.01 0.0465 0.02585" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                  <body name="Body_RAR" pos="0.071179 0.046601 0">
                    <inertial pos="-0.051509 -0.002164 -0.069388" quat="0.590382 0.36098 0.63349 0.346169" mass="1.08735" diaginertia="0.00572705 0.00557313 0.00318932"/>
                    <joint name="RAR" range="-0.191986 0.191986" armature="0.499435" damping="0.1" axis="1 0 0"/>
                    <geom name="Body_RAR_hull0" size="0.07 0.044 0.0436" pos="-0.045 0 0.0003" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                    <geom name="Body_RAR_hull1" size="0.11 0.075 0.03105" pos="-0.0405 -0.005 -0.07435" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                    <body name="rightFoot" pos="0 0 -0.106359">
                      <inertial pos="-0.040479 -0.005 0.00363" mass="0.220224" diaginertia="0.000424972 0.000905427 0.00132846"/>
                      <geom name="rightFoot_sole" size="0.111 0.076 0.00363" pos="-0.040479 -0.005 0.00363" type="box" contype="2" friction="0.4" rgba="0.1 0.1 0.1 1"/>
                      <site name="rfoot_corner0" pos="-0.142379 -0.0719 0" rgba="1 0.5 0 1"/>
                      <site name="rfoot_corner1" pos="-0.142379 0.0619 0" rgba="1 0.5 0 1"/>
                      <site name="rfoot_corner2" pos="0.0298175 -0.0719 0" rgba="1 0.5 0 1"/>
                      <site name="rfoot_corner3" pos="0.0298175 0.0619 0" rgba="1 0.5 0 1"/>
                      <site name="rfoot_mid" size="0.006" pos="-0.040479 -0.005 0" rgba="1 0 0 1"/>
                      <site name="rfoot_ball" size="0.006" pos="0.020521 -0.005 0" rgba="1 0 1 1"/>
                      <site name="rfoot_sole" size="0.004" pos="-0.040479 -0.005 0" rgba="0 0 1 1"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
        <body name="Body_LHY" pos="0 0.0885 -0.076469">
          <inertial pos="0.034707 3.7e-05 -0.072615" quat="0.365521 0.606077 0.604626 0.365367" mass="0.895438" diaginertia="0.00310357 0.00253947 0.00139786"/>
          <joint name="LHY" range="-1.5708 1.5708" armature="0.3125" damping="0.1"/>
          <geom name="Body_LHY_hull0" size="0.07535 0.027 0.02585" pos="0.00715 0 -0.02485" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
          <geom name="Body_LHY_hull1" size="0.08045 0.048 0.04415" pos="0.00615 0 -0.09485" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
          <body name="Body_LHR" pos="0.0529 0 -0.091004">
            <inertial pos="-0.049748 0.012531 -0.015644" quat="0.915329 -0.33628 0.0916066 0.201737" mass="2.09481" diaginertia="0.00444849 0.00405259 0.00291639"/>
            <joint name="LHR" range="-0.488692 0.488692" armature="1.27856" damping="0.1" axis="1 0 0"/>
            <geom name="Body_LHR_hull" size="0.0628 0.048 0.0816" pos="-0.0507 0 0.0005" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
            <body name="Body_LHP" pos="-0.0529 0.065575 0">
              <inertial pos="0.019505 -0.059577 -0.175202" quat="0.998998 0.0176755 0.00819062 0.0402852" mass="3.05671" diaginertia="0.0320084 0.0296837 0.00905165"/>
              <joint name="LHP" range="-1.48353 1.6057" armature="0.2" damping="0.1" axis="0 1 0"/>
              <geom name="Body_LHP_thigh0" size="0.05535 0.07445 0.0258" pos="0.00385 -0.06095 0.0258" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
              <geom name="Body_LHP_thigh1" size="0.0656 0.0756 0.03" pos="0.0141 -0.0598 -0.03" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
              <geom name="Body_LHP_thigh2" size="0.0682 0.07655 0.03" pos="0.0221 -0.05895 -0.09" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
              <geom name="Body_LHP_thigh3" size="0.0665 0.07545 0.04" pos="0.0268 -0.06005 -0.16" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
              <geom name="Body_LHP_thigh4" size="0.0628 0.0731 0.03" pos="0.0305 -0.0624 -0.23" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
              <geom name="Body_LHP_thigh5" size="0.0572 0.07095 0.03575" pos="0.0058 -0.06455 -0.29575" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
              <body name="Body_LKP" pos="0 -0.044501 -0.280007">
                <inertial pos="0.012825 -0.007276 -0.171431" quat="0.99532 0.0892604 0.0361896 0.00780236" mass="1.96091" diaginertia="0.0252688 0.0231257 0.0057683"/>
                <joint name="LKP" range="-0.069813 2.60054" armature="0.128" damping="0.1" axis="0 1 0"/>
                <geom name="Body_LKP_shin0" size="0.05535 0.05755 0.0257" pos="0.00395 -0.02535 0.0257" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <geom name="Body_LKP_shin1" size="0.06405 0.0708 0.03" pos="0.01265 -0.0201 -0.03" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <geom name="Body_LKP_shin2" size="0.05775 0.0729 0.03" pos="0.02545 -0.0181 -0.09" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <geom name="Body_LKP_shin3" size="0.0641 0.07645 0.04" pos="0.0167 -0.01455 -0.16" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <geom name="Body_LKP_shin4" size="0.058 0.07645 0.03" pos="0.0085 -0.01455 -0.23" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <geom name="Body_LKP_shin5" size="0.04715 0.0744 0.0329" pos="-0.00115 -0.0166 -0.2929" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <body name="Body_LAP" pos="0 0.024755 -0.279942">
                  <inertial pos="0.01987 -0.045969 0.011507" quat="0.319241 0.66368 0.546725 0.398379" mass="1.77219" diaginertia="0.00359577 0.00323339 0.00229257"/>
                  <joint name="LAP" range="-1.29154 1.69297" armature="0.3125" damping="0.1" axis="0 1 0"/>
                  <geom name="Body_LAP_hull" size="0.07 0.048 0.06985" pos="0.01 -0.0465 0.02585" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                  <body name="Body_LAR" pos="0.071179 -0.046601 0">
                    <inertial pos="-0.051509 0.002164 -0.069388" quat="0.346169 0.63349 0.36098 0.590382" mass="1.08735" diaginertia="0.00572705 0.00557313 0.00318932"/>
                    <joint name="LAR" range="-0.191986 0.191986" armature="0.499435" damping="0.1" axis="1 0 0"/>
                    <geom name="Body_LAR_hull0" size="0.07 0.044 0.0436" pos="-0.045 0 0.0003" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                    <geom name="Body_LAR_hull1" size="0.11 0.075 0.03105" pos="-0.0405 0.005 -0.07435" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                    <body name="leftFoot" pos="0 0 -0.106359">
                      <inertial pos="-0.040479 0.005 0.00363" mass="0.220224" diaginertia="0.000424972 0.000905427 0.00132846"/>
                      <geom name="leftFoot_sole" size="0.111 0.076 0.00363" pos="-0.040479 0.005 0.00363" type="box" contype="2" friction="0.4" rgba="0.1 0.1 0.1 1"/>
                      <site name="lfoot_corner0" pos="-0.142379 0.0719 0" rgba="1 0.5 0 1"/>
                      <site name="lfoot_corner1" pos="-0.142379 -0.0619 0" rgba="1 0.5 0 1"/>
                      <site name="lfoot_corner2" pos="0.0298175 0.0719 0" rgba="1 0.5 0 1"/>
                      <site name="lfoot_corner3" pos="0.0298175 -0.0619 0" rgba="1 0.5 0 1"/>
                      <site name="lfoot_mid" size="0.006" pos="-0.040479 0.005 0" rgba="1 0 0 1"/>
                      <site name="lfoot_ball" size="0.006" pos="0.020521 0.005 0" rgba="1 0 1 1"/>
                      <site name="lfoot_sole" size="0.004" pos="-0.040479 0.005 0" rgba="0 0 1 1"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="Body_RSP" pos="0 -0.1415 0">
        <inertial pos="0.016721 -0.057041 1e-05" quat="0.251846 0.661322 -0.251278 0.660368" mass="0.70091" diaginertia="0.00134754 0.00115922 0.0008177"/>
        <joint name="RSP" range="-2.96704 2.96704" armature="0.105786" damping="0.1" axis="0 1 0"/>
        <geom name="Body_RSP_hull" size="0.06605 0.058 0.055" pos="-0.00405 -0.0625 0" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
        <body name="Body_RSR" pos="0.0269 -0.072 0">
          <inertial pos="-0.036208 8.3e-05 -0.001267" quat="0.504979 0.491908 0.52511 0.47674" mass="0.44805" diaginertia="0.000408472 0.000390647 0.00029175"/>
          <joint name="RSR" range="-2.61799 0.593412" ref="0.261799" armature="0.05" damping="0.1" axis="1 0 0"/>
          <geom name="Body_RSR_hull" size="0.043 0.0529 0.06095" pos="-0.0269 0 -0.00805" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
          <body name="Body_RSY" pos="-0.0269 0 -0.0245">
            <inertial pos="0.004561 -3.1e-05 -0.090782" quat="0.997658 0.00405203 -0.0667626 0.0143082" mass="1.25148" diaginertia="0.00403433 0.0039536 0.000595952"/>
            <joint name="RSY" range="-2.96704 2.96704" armature="0.05" damping="0.1"/>
            <geom name="Body_RSY_hull0" size="0.03185 0.0429 0.0269" pos="0.01715 0.0001 -0.1576" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
            <geom name="Body_RSY_hull1" size="0.043 0.043 0.05765" pos="0 0 -0.10265" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
            <body name="Body_REP" pos="0.021994 0.018 -0.157505">
              <inertial pos="-0.021735 -0.017831 -0.061087" quat="0.986849 -0.0136503 0.0171496 -0.160151" mass="0.477936" diaginertia="0.000546673 0.000534579 0.000142079"/>
              <joint name="REP" range="-2.32129 0.244346" ref="0.174533" armature="0.05" damping="0.1" axis="0 1 0"/>
              <geom name="Body_REP_hull" size="0.04615 0.043 0.0381" pos="-0.01885 -0.018 -0.0109" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
              <body name="Body_RWY" pos="-0.021994 -0.018 -0.111408">
                <inertial pos="-0.00122 -0.000635 -0.023804" quat="0.997722 -0.0667503 -0.0094649 -0.00216642" mass="0.582855" diaginertia="0.000687939 0.00061639 0.000325761"/>
                <joint name="RWY" range="-2.96704 2.96704" armature="0.05" damping="0.1"/>
                <geom name="Body_RWY_hull0" size="0.043 0.0429 0.03685" pos="0 0 0.02855" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <geom name="Body_RWY_hull1" size="0.0333 0.0429 0.0356" pos="-0.0053 0 -0.0439" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <body name="Body_RWP" pos="0 0.01 -0.05255">
                  <inertial pos="-0.000258 -0.011442 -0.046147" quat="0.594729 0.393943 0.567454 0.411221" mass="0.113152" diaginertia="0.000160485 0.000129165 0.000105548"/>
                  <joint name="RWP" range="-1.5708 1.5708" armature="0.05" damping="0.1" axis="0 1 0"/>
                  <geom name="Body_RWP_hull" size="0.0447244 0.0319883 0.0469999" pos="0 -0.0210058 -0.0517442" quat="0.653281 -0.270598 0.653281 -0.270598" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                  <body name="rightPalm" pos="0 0.001068 -0.077737">
                    <inertial pos="0 0 0" quat="0.653281 -0.270598 0.653281 -0.270598" mass="0.0650341" diaginertia="3.07261e-05 3.90935e-05 8.54079e-06"/>
                    <geom name="rightPalm_plate" size="0.019748 0.002 0.037595" quat="0.653281 -0.270598 0.653281 -0.270598" type="box" contype="2" friction="0.4" rgba="0.25 0.25 0.25 1"/>
                    <site name="rhand_push" size="0.006" pos="0 0.00141421 -0.00141421" quat="0.653282 0.270598 0.270598 -0.653281" rgba="1 0.2 0.2 1"/>
                    <site name="rhand_grasp" size="0.006" pos="0 0.0155563 -0.0155563" quat="0.653282 0.270598 0.270598 -0.653281" rgba="0.2 0.2 1 1"/>
                    <site name="rhand_pull" size="0.006" pos="0 0.0014142 -0.0296984" quat="0.653282 0.270598 0.270598 -0.653281" rgba="1 0.2 0.2 1"/>
                  </body>
                  <body name="RF1_proximal" pos="0.028499 -0.031975 -0.095223" quat="0.270598 0.653281 -0.270598 -0.653281">
                    <inertial pos="0 0 0" mass="0.0130068" diaginertia="5.54958e-07 1.38739e-06 1.38739e-06"/>
                    <joint name="RF1" range="-0.017453 1.58825" armature="0.0065536" pos="-0.016 0 0" axis="0 0 -1"/>
                    <geom name="RF1_proximal_box" size="0.016 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                    <body name="RF1_medial" pos="0.027 0 0">
                      <inertial pos="0 0 0" mass="0.00650341" diaginertia="2.77479e-07 4.01044e-07 4.01044e-07"/>
                      <joint name="RF1_2" range="-0.017453 1.58825" armature="0.0065536" pos="-0.011 0 0" axis="0 0 -1"/>
                      <geom name="RF1_medial_box" size="0.011 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      <body name="RF1_distal" pos="0.025 0 0">
                        <inertial pos="-0.004 0 0" mass="0.010839" diaginertia="4.62465e-07 5.92533e-07 5.92533e-07"/>
                        <joint name="RF1_3" range="-0.017453 1.58825" armature="0.0065536" pos="-0.014 0 0" axis="0 0 -1"/>
                        <geom name="RF1_distal_box" size="0.01 0.008 0.008" pos="-0.004 0 0" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                        <geom name="RF1_distal_tip" size="0.011" pos="0.006 0 0" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      </body>
                    </body>
                  </body>
                  <body name="RF2_proximal" pos="0.009499 -0.031975 -0.095223" quat="0.270598 0.653281 -0.270598 -0.653281">
                    <inertial pos="0 0 0" mass="0.0130068" diaginertia="5.54958e-07 1.38739e-06 1.38739e-06"/>
                    <joint name="RF2" range="-0.017453 1.58825" armature="0.0065536" pos="-0.016 0 0" axis="0 0 -1"/>
                    <geom name="RF2_proximal_box" size="0.016 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                    <body name="RF2_medial" pos="0.027 0 0">
                      <inertial pos="0 0 0" mass="0.00650341" diaginertia="2.77479e-07 4.01044e-07 4.01044e-07"/>
                      <joint name="RF2_2" range="-0.017453 1.58825" armature="0.0065536" pos="-0.011 0 0" axis="0 0 -1"/>
                      <geom name="RF2_medial_box" size="0.011 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      <body name="RF2_distal" pos="0.025 0 0">
                        <inertial pos="-0.004 0 0" mass="0.010839" diaginertia="4.62465e-07 5.92533e-07 5.92533e-07"/>
                        <joint name="RF2_3" range="-0.017453 1.58825" armature="0.0065536" pos="-0.014 0 0" axis="0 0 -1"/>
                        <geom name="RF2_distal_box" size="0.01 0.008 0.008" pos="-0.004 0 0" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                        <geom name="RF2_distal_tip" size="0.011" pos="0.006 0 0" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      </body>
                    </body>
                  </body>
                  <body name="RF3_proximal" pos="-0.009501 -0.031975 -0.095223" quat="0.270598 0.653281 -0.270598 -0.653281">
                    <inertial pos="0 0 0" mass="0.0130068" diaginertia="5.54958e-07 1.38739e-06 1.38739e-06"/>
                    <joint name="RF3" range="-0.017453 1.58825" armature="0.0065536" pos="-0.016 0 0" axis="0 0 -1"/>
                    <geom name="RF3_proximal_box" size="0.016 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                    <body name="RF3_medial" pos="0.027 0 0">
                      <inertial pos="0 0 0" mass="0.00650341" diaginertia="2.77479e-07 4.01044e-07 4.01044e-07"/>
                      <joint name="RF3_2" range="-0.017453 1.58825" armature="0.0065536" pos="-0.011 0 0" axis="0 0 -1"/>
                      <geom name="RF3_medial_box" size="0.011 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      <body name="RF3_distal" pos="0.025 0 0">
                        <inertial pos="-0.004 0 0" mass="0.010839" diaginertia="4.62465e-07 5.92533e-07 5.92533e-07"/>
                        <joint name="RF3_3" range="-0.017453 1.58825" armature="0.0065536" pos="-0.014 0 0" axis="0 0 -1"/>
                        <geom name="RF3_distal_box" size="0.01 0.008 0.008" pos="-0.004 0 0" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                        <geom name="RF3_distal_tip" size="0.011" pos="0.006 0 0" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      </body>
                    </body>
                  </body>
                  <body name="RF4_proximal" pos="-0.028501 -0.031975 -0.095223" quat="0.270598 0.653281 -0.270598 -0.653281">
                    <inertial pos="0 0 0" mass="0.0130068" diaginertia="5.54958e-07 1.38739e-06 1.38739e-06"/>
                    <joint name="RF4" range="-0.017453 1.58825" armature="0.0065536" pos="-0.016 0 0" axis="0 0 -1"/>
                    <geom name="RF4_proximal_box" size="0.016 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                    <body name="RF4_medial" pos="0.027 0 0">
                      <inertial pos="0 0 0" mass="0.00650341" diaginertia="2.77479e-07 4.01044e-07 4.01044e-07"/>
                      <joint name="RF4_2" range="-0.017453 1.58825" armature="0.0065536" pos="-0.011 0 0" axis="0 0 -1"/>
                      <geom name="RF4_medial_box" size="0.011 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      <body name="RF4_distal" pos="0.025 0 0">
                        <inertial pos="-0.004 0 0" mass="0.010839" diaginertia="4.62465e-07 5.92533e-07 5.92533e-07"/>
                        <joint name="RF4_3" range="-0.017453 1.58825" armature="0.0065536" pos="-0.014 0 0" axis="0 0 -1"/>
                        <geom name="RF4_distal_box" size="0.01 0.008 0.008" pos="-0.004 0 0" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                        <geom name="RF4_distal_tip" size="0.011" pos="0.006 0 0" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      </body>
                    </body>
                  </body>
                  <body name="RF5_proximal" pos="0.020489 0.018556 -0.044693" quat="0.270598 0.653281 0.270598 0.653281">
                    <inertial pos="0 0 0" mass="0.0130068" diaginertia="5.54958e-07 1.38739e-06 1.38739e-06"/>
                    <joint name="RF5" range="-0.017453 1.58825" armature="0.0065536" pos="-0.016 0 0" axis="0 0 -1"/>
                    <geom name="RF5_proximal_box" size="0.016 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                    <body name="RF5_medial" pos="0.027 0 0">
                      <inertial pos="0 0 0" mass="0.00650341" diaginertia="2.77479e-07 4.01044e-07 4.01044e-07"/>
                      <joint name="RF5_2" range="-0.017453 1.58825" armature="0.0065536" pos="-0.011 0 0" axis="0 0 -1"/>
                      <geom name="RF5_medial_box" size="0.011 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      <body name="RF5_distal" pos="0.025 0 0">
                        <inertial pos="-0.004 0 0" mass="0.010839" diaginertia="4.62465e-07 5.92533e-07 5.92533e-07"/>
                        <joint name="RF5_3" range="-0.017453 1.58825" armature="0.0065536" pos="-0.014 0 0" axis="0 0 -1"/>
                        <geom name="RF5_distal_box" size="0.01 0.008 0.008" pos="-0.004 0 0" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                        <geom name="RF5_distal_tip" size="0.011" pos="0.006 0 0" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="Body_LSP" pos="0 0.1415 0">
        <inertial pos="0.016721 0.057041 1e-05" quat="-0.251846 0.661322 0.251278 0.660368" mass="0.70091" diaginertia="0.00134754 0.00115922 0.0008177"/>
        <joint name="LSP" range="-2.96704 2.96704" armature="0.105786" damping="0.1" axis="0 1 0"/>
        <geom name="Body_LSP_hull" size="0.06605 0.058 0.055" pos="-0.00405 0.0625 0" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
        <body name="Body_LSR" pos="0.0269 0.072 0">
          <inertial pos="-0.036208 -8.3e-05 -0.001267" quat="0.47674 0.52511 0.491908 0.504979" mass="0.44805" diaginertia="0.000408472 0.000390647 0.00029175"/>
          <joint name="LSR" range="-0.593412 2.61799" ref="-0.261799" armature="0.05" damping="0.1" axis="1 0 0"/>
          <geom name="Body_LSR_hull" size="0.043 0.0529 0.06095" pos="-0.0269 0 -0.00805" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
          <body name="Body_LSY" pos="-0.0269 0 -0.0245">
            <inertial pos="0.004561 3.1e-05 -0.090782" quat="0.997604 -0.00388174 -0.0670014 -0.0167889" mass="1.25148" diaginertia="0.00402264 0.00395359 0.00059574"/>
            <joint name="LSY" range="-2.96704 2.96704" armature="0.05" damping="0.1"/>
            <geom name="Body_LSY_hull0" size="0.03185 0.0429 0.0269" pos="0.01715 -0.0001 -0.1576" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
            <geom name="Body_LSY_hull1" size="0.043 0.043 0.05765" pos="0 0 -0.10265" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
            <body name="Body_LEP" pos="0.021994 -0.018 -0.157505">
              <inertial pos="-0.021735 0.017831 -0.061087" quat="0.986849 0.0136503 0.0171496 0.160151" mass="0.477936" diaginertia="0.000546673 0.000534579 0.000142079"/>
              <joint name="LEP" range="-2.32129 0.244346" ref="0.174533" armature="0.05" damping="0.1" axis="0 1 0"/>
              <geom name="Body_LEP_hull" size="0.04615 0.043 0.0381" pos="-0.01885 0.018 -0.0109" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
              <body name="Body_LWY" pos="-0.021994 0.018 -0.111408">
                <inertial pos="-0.00122 0.000635 -0.023804" quat="0.997722 0.0667503 -0.0094649 0.00216642" mass="0.582855" diaginertia="0.000687939 0.00061639 0.000325761"/>
                <joint name="LWY" range="-2.96704 2.96704" armature="0.05" damping="0.1"/>
                <geom name="Body_LWY_hull0" size="0.043 0.0429 0.03685" pos="0 0 0.02855" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <geom name="Body_LWY_hull1" size="0.0333 0.0429 0.0356" pos="-0.0053 0 -0.0439" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                <body name="Body_LWP" pos="0 -0.01 -0.05255">
                  <inertial pos="-0.000258 0.011442 -0.046147" quat="0.411221 0.567454 0.393943 0.594729" mass="0.113152" diaginertia="0.000160485 0.000129165 0.000105548"/>
                  <joint name="LWP" range="-1.64061 1.5708" armature="0.05" damping="0.1" axis="0 1 0"/>
                  <geom name="Body_LWP_hull" size="0.0447244 0.0319883 0.0469999" pos="0 0.0210058 -0.0517442" quat="0.653281 0.270598 0.653281 0.270598" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
                  <body name="leftPalm" pos="0 -0.001068 -0.077737">
                    <inertial pos="0 0 0" quat="0.653281 0.270598 0.653281 0.270598" mass="0.0650341" diaginertia="3.07261e-05 3.90935e-05 8.54079e-06"/>
                    <geom name="leftPalm_plate" size="0.019748 0.002 0.037595" quat="0.653281 0.270598 0.653281 0.270598" type="box" contype="2" friction="0.4" rgba="0.25 0.25 0.25 1"/>
                    <site name="lhand_push" size="0.006" pos="0 -0.00141421 -0.00141421" quat="0.653282 -0.270598 0.270598 0.653281" rgba="1 0.2 0.2 1"/>
                    <site name="lhand_grasp" size="0.006" pos="0 -0.0155563 -0.0155563" quat="0.653282 -0.270598 0.270598 0.653281" rgba="0.2 0.2 1 1"/>
                    <site name="lhand_pull" size="0.006" pos="0 -0.0014142 -0.0296984" quat="0.653282 -0.270598 0.270598 0.653281" rgba="1 0.2 0.2 1"/>
                  </body>
                  <body name="LF1_proximal" pos="0.028499 0.031985 -0.095233" quat="0.653281 0.270598 0.653281 0.270598">
                    <inertial pos="0 0 0" mass="0.0130068" diaginertia="5.54958e-07 1.38739e-06 1.38739e-06"/>
                    <joint name="LF1" range="-0.017453 1.58825" armature="0.0065536" pos="-0.016 0 0" axis="0 0 -1"/>
                    <geom name="LF1_proximal_box" size="0.016 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                    <body name="LF1_medial" pos="0.027 0 0">
                      <inertial pos="0 0 0" mass="0.00650341" diaginertia="2.77479e-07 4.01044e-07 4.01044e-07"/>
                      <joint name="LF1_2" range="-0.017453 1.58825" armature="0.0065536" pos="-0.011 0 0" axis="0 0 -1"/>
                      <geom name="LF1_medial_box" size="0.011 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      <body name="LF1_distal" pos="0.025 0 0">
                        <inertial pos="-0.004 0 0" mass="0.010839" diaginertia="4.62465e-07 5.92533e-07 5.92533e-07"/>
                        <joint name="LF1_3" range="-0.017453 1.58825" armature="0.0065536" pos="-0.014 0 0" axis="0 0 -1"/>
                        <geom name="LF1_distal_box" size="0.01 0.008 0.008" pos="-0.004 0 0" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                        <geom name="LF1_distal_tip" size="0.011" pos="0.006 0 0" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      </body>
                    </body>
                  </body>
                  <body name="LF2_proximal" pos="0.009499 0.031985 -0.095233" quat="0.653281 0.270598 0.653281 0.270598">
                    <inertial pos="0 0 0" mass="0.0130068" diaginertia="5.54958e-07 1.38739e-06 1.38739e-06"/>
                    <joint name="LF2" range="-0.017453 1.58825" armature="0.0065536" pos="-0.016 0 0" axis="0 0 -1"/>
                    <geom name="LF2_proximal_box" size="0.016 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                    <body name="LF2_medial" pos="0.027 0 0">
                      <inertial pos="0 0 0" mass="0.00650341" diaginertia="2.77479e-07 4.01044e-07 4.01044e-07"/>
                      <joint name="LF2_2" range="-0.017453 1.58825" armature="0.0065536" pos="-0.011 0 0" axis="0 0 -1"/>
                      <geom name="LF2_medial_box" size="0.011 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      <body name="LF2_distal" pos="0.025 0 0">
                        <inertial pos="-0.004 0 0" mass="0.010839" diaginertia="4.62465e-07 5.92533e-07 5.92533e-07"/>
                        <joint name="LF2_3" range="-0.017453 1.58825" armature="0.0065536" pos="-0.014 0 0" axis="0 0 -1"/>
                        <geom name="LF2_distal_box" size="0.01 0.008 0.008" pos="-0.004 0 0" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                        <geom name="LF2_distal_tip" size="0.011" pos="0.006 0 0" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      </body>
                    </body>
                  </body>
                  <body name="LF3_proximal" pos="-0.009501 0.031985 -0.095233" quat="0.653281 0.270598 0.653281 0.270598">
                    <inertial pos="0 0 0" mass="0.0130068" diaginertia="5.54958e-07 1.38739e-06 1.38739e-06"/>
                    <joint name="LF3" range="-0.017453 1.58825" armature="0.0065536" pos="-0.016 0 0" axis="0 0 -1"/>
                    <geom name="LF3_proximal_box" size="0.016 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                    <body name="LF3_medial" pos="0.027 0 0">
                      <inertial pos="0 0 0" mass="0.00650341" diaginertia="2.77479e-07 4.01044e-07 4.01044e-07"/>
                      <joint name="LF3_2" range="-0.017453 1.58825" armature="0.0065536" pos="-0.011 0 0" axis="0 0 -1"/>
                      <geom name="LF3_medial_box" size="0.011 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      <body name="LF3_distal" pos="0.025 0 0">
                        <inertial pos="-0.004 0 0" mass="0.010839" diaginertia="4.62465e-07 5.92533e-07 5.92533e-07"/>
                        <joint name="LF3_3" range="-0.017453 1.58825" armature="0.0065536" pos="-0.014 0 0" axis="0 0 -1"/>
                        <geom name="LF3_distal_box" size="0.01 0.008 0.008" pos="-0.004 0 0" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                        <geom name="LF3_distal_tip" size="0.011" pos="0.006 0 0" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      </body>
                    </body>
                  </body>
                  <body name="LF4_proximal" pos="-0.028501 0.031985 -0.095233" quat="0.653281 0.270598 0.653281 0.270598">
                    <inertial pos="0 0 0" mass="0.0130068" diaginertia="5.54958e-07 1.38739e-06 1.38739e-06"/>
                    <joint name="LF4" range="-0.017453 1.58825" armature="0.0065536" pos="-0.016 0 0" axis="0 0 -1"/>
                    <geom name="LF4_proximal_box" size="0.016 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                    <body name="LF4_medial" pos="0.027 0 0">
                      <inertial pos="0 0 0" mass="0.00650341" diaginertia="2.77479e-07 4.01044e-07 4.01044e-07"/>
                      <joint name="LF4_2" range="-0.017453 1.58825" armature="0.0065536" pos="-0.011 0 0" axis="0 0 -1"/>
                      <geom name="LF4_medial_box" size="0.011 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      <body name="LF4_distal" pos="0.025 0 0">
                        <inertial pos="-0.004 0 0" mass="0.010839" diaginertia="4.62465e-07 5.92533e-07 5.92533e-07"/>
                        <joint name="LF4_3" range="-0.017453 1.58825" armature="0.0065536" pos="-0.014 0 0" axis="0 0 -1"/>
                        <geom name="LF4_distal_box" size="0.01 0.008 0.008" pos="-0.004 0 0" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                        <geom name="LF4_distal_tip" size="0.011" pos="0.006 0 0" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      </body>
                    </body>
                  </body>
                  <body name="LF5_proximal" pos="0.020489 -0.018566 -0.044683" quat="0.653281 0.270598 -0.653281 -0.270598">
                    <inertial pos="0 0 0" mass="0.0130068" diaginertia="5.54958e-07 1.38739e-06 1.38739e-06"/>
                    <joint name="LF5" range="-0.017453 1.58825" armature="0.0065536" pos="-0.016 0 0" axis="0 0 -1"/>
                    <geom name="LF5_proximal_box" size="0.016 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                    <body name="LF5_medial" pos="0.027 0 0">
                      <inertial pos="0 0 0" mass="0.00650341" diaginertia="2.77479e-07 4.01044e-07 4.01044e-07"/>
                      <joint name="LF5_2" range="-0.017453 1.58825" armature="0.0065536" pos="-0.011 0 0" axis="0 0 -1"/>
                      <geom name="LF5_medial_box" size="0.011 0.008 0.008" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      <body name="LF5_distal" pos="0.025 0 0">
                        <inertial pos="-0.004 0 0" mass="0.010839" diaginertia="4.62465e-07 5.92533e-07 5.92533e-07"/>
                        <joint name="LF5_3" range="-0.017453 1.58825" armature="0.0065536" pos="-0.014 0 0" axis="0 0 -1"/>
                        <geom name="LF5_distal_box" size="0.01 0.008 0.008" pos="-0.004 0 0" type="box" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                        <geom name="LF5_distal_tip" size="0.011" pos="0.006 0 0" contype="2" friction="0.4" rgba="0.3 0.3 0.3 1"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="Body_NK1" pos="0 -2.1e-05 0.148299">
        <inertial pos="0 0 0" mass="0.10839" diaginertia="1.73424e-05 1.73424e-05 1.73424e-05"/>
        <joint name="NK1" range="-0.523599 0.523599" armature="0.05" damping="0.1" axis="0.707107 0.707107 0"/>
        <body name="Body_NK2">
          <inertial pos="0.010689 -3e-05 0.032123" quat="0.415929 0.41584 -0.570069 0.573674" mass="0.297261" diaginertia="0.00209717 0.00174446 0.00166859"/>
          <joint name="NK2" range="-0.523599 0.523599" armature="0.05" damping="0.1" axis="-0.707107 0.707107 0"/>
          <geom name="Body_NK2_hull" size="0.09465 0.09495 0.08305" pos="0.01025 -5e-05 0.02135" type="box" contype="2" friction="0.4" rgba="0.85 0.85 0.88 1"/>
        </body>
      </body>
    </body>
    <body name="ladder">
      <geom name="ladder_rung0" size="0.02 0.265" pos="0.35 0 0.25" quat="0.707107 -0.707107 0 0" type="capsule" group="1" friction="0.4" rgba="0.76 0.57 0.36 1"/>
      <geom name="ladder_rung1" size="0.02 0.265" pos="0.35 0 0.5" quat="0.707107 -0.707107 0 0" type="capsule" group="1" friction="0.4" rgba="0.76 0.57 0.36 1"/>
      <geom name="ladder_rung2" size="0.02 0.265" pos="0.35 0 0.75" quat="0.707107 -0.707107 0 0" type="capsule" group="1" friction="0.4" rgba="0.76 0.57 0.36 1"/>
      <geom name="ladder_rung3" size="0.02 0.265" pos="0.35 0 1" quat="0.707107 -0.707107 0 0" type="capsule" group="1" friction="0.4" rgba="0.76 0.57 0.36 1"/>
      <geom name="ladder_rung4" size="0.02 0.265" pos="0.35 0 1.25" quat="0.707107 -0.707107 0 0" type="capsule" group="1" friction="0.4" rgba="0.76 0.57 0.36 1"/>
      <geom name="ladder_rung5" size="0.02 0.265" pos="0.35 0 1.5" quat="0.707107 -0.707107 0 0" type="capsule" group="1" friction="0.4" rgba="0.76 0.57 0.36 1"/>
      <geom name="ladder_rung6" size="0.02 0.265" pos="0.35 0 1.75" quat="0.707107 -0.707107 0 0" type="capsule" group="1" friction="0.4" rgba="0.76 0.57 0.36 1"/>
      <geom name="ladder_rung7" size="0.02 0.265" pos="0.35 0 2" quat="0.707107 -0.707107 0 0" type="capsule" group="1" friction="0.4" rgba="0.76 0.57 0.36 1"/>
      <geom name="ladder_stringer_left" size="0.04 0.015 1.15" pos="0.35 0.265 1.15" type="box" group="1" friction="0.4" rgba="0.55 0.38 0.22 1"/>
      <geom name="ladder_stringer_right" size="0.04 0.015 1.15" pos="0.35 -0.265 1.15" type="box" group="1" friction="0.4" rgba="0.55 0.38 0.22 1"/>
      <site name="ladder_rung0" size="0.006" pos="0.35 0 0.25" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung1" size="0.006" pos="0.35 0 0.5" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung2" size="0.006" pos="0.35 0 0.75" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung3" size="0.006" pos="0.35 0 1" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung4" size="0.006" pos="0.35 0 1.25" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung5" size="0.006" pos="0.35 0 1.5" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung6" size="0.006" pos="0.35 0 1.75" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung7" size="0.006" pos="0.35 0 2" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung0_top" size="0.006" pos="0.35 0 0.27" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung1_top" size="0.006" pos="0.35 0 0.52" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung2_top" size="0.006" pos="0.35 0 0.77" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung3_top" size="0.006" pos="0.35 0 1.02" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung4_top" size="0.006" pos="0.35 0 1.27" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung5_top" size="0.006" pos="0.35 0 1.52" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung6_top" size="0.006" pos="0.35 0 1.77" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung7_top" size="0.006" pos="0.35 0 2.02" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung0_front" size="0.006" pos="0.33 0 0.25" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung1_front" size="0.006" pos="0.33 0 0.5" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung2_front" size="0.006" pos="0.33 0 0.75" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung3_front" size="0.006" pos="0.33 0 1" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung4_front" size="0.006" pos="0.33 0 1.25" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung5_front" size="0.006" pos="0.33 0 1.5" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung6_front" size="0.006" pos="0.33 0 1.75" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung7_front" size="0.006" pos="0.33 0 2" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung0_back" size="0.006" pos="0.37 0 0.25" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung1_back" size="0.006" pos="0.37 0 0.5" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung2_back" size="0.006" pos="0.37 0 0.75" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung3_back" size="0.006" pos="0.37 0 1" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung4_back" size="0.006" pos="0.37 0 1.25" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung5_back" size="0.006" pos="0.37 0 1.5" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung6_back" size="0.006" pos="0.37 0 1.75" rgba="0.9 0.1 0.1 0.5"/>
      <site name="ladder_rung7_back" size="0.006" pos="0.37 0 2" rgba="0.9 0.1 0.1 0.5"/>
    </body>
  </worldbody>

  <equality>
    <joint name="couple_RF1_2" joint1="RF1_2" joint2="RF1" solref="0.004"/>
    <joint name="couple_RF1_3" joint1="RF1_3" joint2="RF1" solref="0.004"/>
    <joint name="couple_RF2_2" joint1="RF2_2" joint2="RF2" solref="0.004"/>
    <joint name="couple_RF2_3" joint1="RF2_3" joint2="RF2" solref="0.004"/>
    <joint name="couple_RF3_2" joint1="RF3_2" joint2="RF3" solref="0.004"/>
    <joint name="couple_RF3_3" joint1="RF3_3" joint2="RF3" solref="0.004"/>
    <joint name="couple_RF4_2" joint1="RF4_2" joint2="RF4" solref="0.004"/>
    <joint name="couple_RF4_3" joint1="RF4_3" joint2="RF4" solref="0.004"/>
    <joint name="couple_RF5_2" joint1="RF5_2" joint2="RF5" solref="0.004"/>
    <joint name="couple_RF5_3" joint1="RF5_3" joint2="RF5" solref="0.004"/>
    <joint name="couple_LF1_2" joint1="LF1_2" joint2="LF1" solref="0.004"/>
    <joint name="couple_LF1_3" joint1="LF1_3" joint2="LF1" solref="0.004"/>
    <joint name="couple_LF2_2" joint1="LF2_2" joint2="LF2" solref="0.004"/>
    <joint name="couple_LF2_3" joint1="LF2_3" joint2="LF2" solref="0.004"/>
    <joint name="couple_LF3_2" joint1="LF3_2" joint2="LF3" solref="0.004"/>
    <joint name="couple_LF3_3" joint1="LF3_3" joint2="LF3" solref="0.004"/>
    <joint name="couple_LF4_2" joint1="LF4_2" joint2="LF4" solref="0.004"/>
    <joint name="couple_LF4_3" joint1="LF4_3" joint2="LF4" solref="0.004"/>
    <joint name="couple_LF5_2" joint1="LF5_2" joint2="LF5" solref="0.004"/>
    <joint name="couple_LF5_3" joint1="LF5_3" joint2="LF5" solref="0.004"/>
  </equality>

  <actuator>
    <general name="TSY" joint="TSY" ctrlrange="-3.14158 3.14158" ctrllimited="true" forcelimited="true" forcerange="-71 71" input="pos" biastype="affine" gainprm="1420" biasprm="0 -1420 -49.3376"/>
    <general name="RHY" joint="RHY" ctrlrange="-1.5708 1.5708" ctrllimited="true" forcelimited="true" forcerange="-71 71" input="pos" biastype="affine" gainprm="1420" biasprm="0 -1420 -44.0938"/>
    <general name="LHY" joint="LHY" ctrlrange="-1.5708 1.5708" ctrllimited="true" forcelimited="true" forcerange="-71 71" input="pos" biastype="affine" gainprm="1420" biasprm="0 -1420 -44.0934"/>
    <general name="RHR" joint="RHR" ctrlrange="-0.488692 0.488692" ctrllimited="true" forcelimited="true" forcerange="-95 95" input="pos" biastype="affine" gainprm="1900" biasprm="0 -1900 -123.41"/>
    <general name="LHR" joint="LHR" ctrlrange="-0.488692 0.488692" ctrllimited="true" forcelimited="true" forcerange="-95 95" input="pos" biastype="affine" gainprm="1900" biasprm="0 -1900 -123.41"/>
    <general name="RHP" joint="RHP" ctrlrange="-1.48353 1.6057" ctrllimited="true" forcelimited="true" forcerange="-95 95" input="pos" biastype="affine" gainprm="1900" biasprm="0 -1900 -57.6884"/>
    <general name="LHP" joint="LHP" ctrlrange="-1.48353 1.6057" ctrllimited="true" forcelimited="true" forcerange="-95 95" input="pos" biastype="affine" gainprm="1900" biasprm="0 -1900 -57.6904"/>
    <general name="RKP" joint="RKP" ctrlrange="-0.069813 2.60054" ctrllimited="true" forcelimited="true" forcerange="-95 95" input="pos" biastype="affine" gainprm="1900" biasprm="0 -1900 -39.4762"/>
    <general name="LKP" joint="LKP" ctrlrange="-0.069813 2.60054" ctrllimited="true" forcelimited="true" forcerange="-95 95" input="pos" biastype="affine" gainprm="1900" biasprm="0 -1900 -39.476"/>
    <general name="RAP" joint="RAP" ctrlrange="-1.29154 1.69297" ctrllimited="true" forcelimited="true" forcerange="-71 71" input="pos" biastype="affine" gainprm="1420" biasprm="0 -1420 -43.1858"/>
    <general name="LAP" joint="LAP" ctrlrange="-1.29154 1.69297" ctrllimited="true" forcelimited="true" forcerange="-71 71" input="pos" biastype="affine" gainprm="1420" biasprm="0 -1420 -43.1858"/>
    <general name="RAR" joint="RAR" ctrlrange="-0.191986 0.191986" ctrllimited="true" forcelimited="true" forcerange="-71 71" input="pos" biastype="affine" gainprm="1420" biasprm="0 -1420 -53.7603"/>
    <general name="LAR" joint="LAR" ctrlrange="-0.191986 0.191986" ctrllimited="true" forcelimited="true" forcerange="-71 71" input="pos" biastype="affine" gainprm="1420" biasprm="0 -1420 -53.7603"/>
    <general name="RSP" joint="RSP" ctrlrange="-2.96704 2.96704" ctrllimited="true" forcelimited="true" forcerange="-35 35" input="pos" biastype="affine" gainprm="700" biasprm="0 -700 -23.4805"/>
    <general name="LSP" joint="LSP" ctrlrange="-2.96704 2.96704" ctrllimited="true" forcelimited="true" forcerange="-35 35" input="pos" biastype="affine" gainprm="700" biasprm="0 -700 -23.4688"/>
    <general name="RSR" joint="RSR" ctrlrange="-2.61799 0.593412" ctrllimited="true" forcelimited="true" forcerange="-35 35" input="pos" biastype="affine" gainprm="700" biasprm="0 -700 -24.1121"/>
    <general name="LSR" joint="LSR" ctrlrange="-0.593412 2.61799" ctrllimited="true" forcelimited="true" forcerange="-35 35" input="pos" biastype="affine" gainprm="700" biasprm="0 -700 -24.1114"/>
    <general name="RSY" joint="RSY" ctrlrange="-2.96704 2.96704" ctrllimited="true" forcelimited="true" forcerange="-25 25" input="pos" biastype="affine" gainprm="500" biasprm="0 -500 -10.1627"/>
    <general name="LSY" joint="LSY" ctrlrange="-2.96704 2.96704" ctrllimited="true" forcelimited="true" forcerange="-25 25" input="pos" biastype="affine" gainprm="500" biasprm="0 -500 -10.1627"/>
    <general name="REP" joint="REP" ctrlrange="-2.32129 0.244346" ctrllimited="true" forcelimited="true" forcerange="-25 25" input="pos" biastype="affine" gainprm="500" biasprm="0 -500 -11.5384"/>
    <general name="LEP" joint="LEP" ctrlrange="-2.32129 0.244346" ctrllimited="true" forcelimited="true" forcerange="-25 25" input="pos" biastype="affine" gainprm="500" biasprm="0 -500 -11.5384"/>
    <general name="RWY" joint="RWY" ctrlrange="-2.96704 2.96704" ctrllimited="true" forcelimited="true" forcerange="-9 9" input="pos" biastype="affine" gainprm="180" biasprm="0 -180 -6.04926"/>
    <general name="LWY" joint="LWY" ctrlrange="-2.96704 2.96704" ctrllimited="true" forcelimited="true" forcerange="-9 9" input="pos" biastype="affine" gainprm="180" biasprm="0 -180 -6.04926"/>
    <general name="RWP" joint="RWP" ctrlrange="-1.5708 1.5708" ctrllimited="true" forcelimited="true" forcerange="-9 9" input="pos" biastype="affine" gainprm="180" biasprm="0 -180 -6.10699"/>
    <general name="LWP" joint="LWP" ctrlrange="-1.64061 1.5708" ctrllimited="true" forcelimited="true" forcerange="-9 9" input="pos" biastype="affine" gainprm="180" biasprm="0 -180 -6.107"/>
    <general name="NK1" joint="NK1" ctrlrange="-0.523599 0.523599" ctrllimited="true" forcelimited="true" forcerange="-2.7 2.7" input="pos" biastype="affine" gainprm="54" biasprm="0 -54 -3.35281"/>
    <general name="NK2" joint="NK2" ctrlrange="-0.523599 0.523599" ctrllimited="true" forcelimited="true" forcerange="-2.7 2.7" input="pos" biastype="affine" gainprm="54" biasprm="0 -54 -3.35226"/>
    <general name="RF1" joint="RF1" ctrlrange="-0.017453 1.58825" ctrllimited="true" forcelimited="true" forcerange="-0.8 0.8" input="pos" biastype="affine" gainprm="16" biasprm="0 -16 -0.650645"/>
    <general name="RF2" joint="RF2" ctrlrange="-0.017453 1.58825" ctrllimited="true" forcelimited="true" forcerange="-0.8 0.8" input="pos" biastype="affine" gainprm="16" biasprm="0 -16 -0.650647"/>
    <general name="RF3" joint="RF3" ctrlrange="-0.017453 1.58825" ctrllimited="true" forcelimited="true" forcerange="-0.8 0.8" input="pos" biastype="affine" gainprm="16" biasprm="0 -16 -0.650646"/>
    <general name="RF4" joint="RF4" ctrlrange="-0.017453 1.58825" ctrllimited="true" forcelimited="true" forcerange="-0.8 0.8" input="pos" biastype="affine" gainprm="16" biasprm="0 -16 -0.650644"/>
    <general name="RF5" joint="RF5" ctrlrange="-0.017453 1.58825" ctrllimited="true" forcelimited="true" forcerange="-1.6 1.6" input="pos" biastype="affine" gainprm="32" biasprm="0 -32 -0.920192"/>
    <general name="LF1" joint="LF1" ctrlrange="-0.017453 1.58825" ctrllimited="true" forcelimited="true" forcerange="-0.8 0.8" input="pos" biastype="affine" gainprm="16" biasprm="0 -16 -0.650645"/>
    <general name="LF2" joint="LF2" ctrlrange="-0.017453 1.58825" ctrllimited="true" forcelimited="true" forcerange="-0.8 0.8" input="pos" biastype="affine" gainprm="16" biasprm="0 -16 -0.650647"/>
    <general name="LF3" joint="LF3" ctrlrange="-0.017453 1.58825" ctrllimited="true" forcelimited="true" forcerange="-0.8 0.8" input="pos" biastype="affine" gainprm="16" biasprm="0 -16 -0.650646"/>
    <general name="LF4" joint="LF4" ctrlrange="-0.017453 1.58825" ctrllimited="true" forcelimited="true" forcerange="-0.8 0.8" input="pos" biastype="affine" gainprm="16" biasprm="0 -16 -0.650644"/>
    <general name="LF5" joint="LF5" ctrlrange="-0.017453 1.58825" ctrllimited="true" forcelimited="true" forcerange="-1.6 1.6" input="pos" biastype="affine" gainprm="32" biasprm="0 -32 -0.920192"/>
  </actuator>

  <keyframe>
    <key name="stand" qpos="0 0 1.02388 1 0 0 0 0 0 0 -0.2 0.4 -0.2 0 0 0 -0.2 0.4 -0.2 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0" ctrl="0 0 0 0 0 -0.2 -0.2 0.4 0.4 -0.2 -0.2 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
