# Hardware variants of the Hubo-II+ for the ladder-climbing sweeps (ladderjax.config.load_hardware).
# Every variant is the stock robot below plus its own edits; fields: ladderjax.variants.HardwareVariant.
# Sources: ../shared/method.md ("Experiments to reproduce") and ladderjax/data/hubo2plus.yaml.
description: >-
  The paper's hardware variants (leg pitch +10 deg, knees 1.5 cm thinner, both) and finger
  torque variants, each on otherwise stock hardware.

defaults:
  leg_pitch_extra_deg: 0.0     # stock leg pitch limits (hubo2plus.yaml leg_pitch_limits_comparison.*.stock)
  shin_thickness_delta_m: 0.0  # stock lower legs, shells on
  finger_torque_nm: 0.8        # the real hand: about 0.8 N m on each finger joint (paper)
  thumb_torque_nm: 1.6         # the real hand: about 1.6 N m on the thumb joints (paper)
  friction: 0.4                # planning friction, as in the paper's batch planning

variants:
  # The robot as built (paper's baseline).
  - name: stock

  # Paper's variant (1): hip, knee and ankle pitch limits 10 deg wider at both ends
  # (hubo2plus.yaml leg_pitch_limits_comparison.*.expanded_10deg; openHubo iuvalidate.py).
  - name: legpitch+10
    leg_pitch_extra_deg: 10.0

  # Paper's variant (2): lower legs 1.5 cm thinner, as if the plastic shin shells were removed.
  - name: knees-1.5cm
    shin_thickness_delta_m: -0.015

  # Paper's variant (3): both (1) and (2).
  - name: legpitch+10_knees-1.5cm
    leg_pitch_extra_deg: 10.0
    shin_thickness_delta_m: -0.015

  # Grip strength: a hand about 5x the real one's finger torque (our intermediate step between the
  # real hand and the paper's "very large" 10 N m; the paper also reports the torque a climb needs).
  - name: fingers4Nm
    finger_torque_nm: 4.0
    thumb_torque_nm: 4.0

  # Grip strength: the paper's physics validation first set the finger torque limit very large, 10 N m.
  - name: fingers10Nm
    finger_torque_nm: 10.0
    thumb_torque_nm: 10.0
