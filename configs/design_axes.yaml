# A design map of the Hubo-II+ (ladderjax.config.load_hardware): every combination of the axes
# below is one hardware variant, named from its values (legpitch+0_knees+0cm, ...,
# legpitch+20_knees-3cm). Format: README.md ("Design axes") and ladderjax/config/hardware.py.
description: >-
  Leg pitch limits widened 0..20 deg (step 5) x lower legs 0..3 cm thinner (step 1 cm): 20
  variants, on otherwise stock hardware, to find how much of each change a ladder needs.

defaults:                      # fixed fields of every variant (as configs/hardware.yaml)
  finger_torque_nm: 0.8        # the real hand
  thumb_torque_nm: 1.6
  friction: 0.4                # planning friction, as in the paper's batch planning

axes:                          # the first axis varies slowest
  leg_pitch_extra_deg: {start: 0, stop: 20, step: 5}    # stop inclusive: 0, 5, 10, 15, 20
  shin_thickness_delta_m: [0, -0.01, -0.02, -0.03]      # listed: stock shins first

# name_prefix: map             # optional: map_legpitch+0_knees+0cm, ...
# max_variants: 600            # needed only for more than 500 variants
