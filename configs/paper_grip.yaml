# The paper's 4 hardware variants twice: as configured (the real hand's grip in planning: 0.8 N m
# fingers, 1.6 N m thumbs) and with the grip capped at 10 N m instead, the finger torque the
# paper's physics validation started from (../shared/method.md, "Experiments to reproduce"). The
# method does not say that its batch planner capped grip at the real hand; running both tells
# how much of the gap to the paper the grip cap explains (issue 17).
description: >-
  The paper's 4 variants with the real hand's grip (0.8/1.6 N m) and with a 10 N m grip cap.

defaults:
  leg_pitch_extra_deg: 0.0
  shin_thickness_delta_m: 0.0
  finger_torque_nm: 0.8
  thumb_torque_nm: 1.6
  friction: 0.4

variants:
  - name: stock
  - name: legpitch+10
    leg_pitch_extra_deg: 10.0
  - name: knees-1.5cm
    shin_thickness_delta_m: -0.015
  - name: legpitch+10_knees-1.5cm
    leg_pitch_extra_deg: 10.0
    shin_thickness_delta_m: -0.015
  - name: stock_grip10
    finger_torque_nm: 10.0
    thumb_torque_nm: 10.0
  - name: legpitch+10_grip10
    leg_pitch_extra_deg: 10.0
    finger_torque_nm: 10.0
    thumb_torque_nm: 10.0
  - name: knees-1.5cm_grip10
    shin_thickness_delta_m: -0.015
    finger_torque_nm: 10.0
    thumb_torque_nm: 10.0
  - name: legpitch+10_knees-1.5cm_grip10
    leg_pitch_extra_deg: 10.0
    shin_thickness_delta_m: -0.015
    finger_torque_nm: 10.0
    thumb_torque_nm: 10.0
