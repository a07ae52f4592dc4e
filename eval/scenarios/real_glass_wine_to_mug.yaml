name: real_glass_wine_to_mug
title: "Real vessels: procedural MANO grasp on the rpt wine glass's bowl → YCB mug (raw meshes, revolution alignment)"
kind: glass
requires_data: true
description: >
  The reverse of real_glass_mug_to_wine: the procedural MANO-16 grasp closes on a template
  glass of the wine glass's bowl radius (0.048 m, measured on the imported rpt mesh at
  0.17-0.21 m) at 0.19 m up, sliding ±1 cm, and is retargeted onto the YCB 025 mug scan through
  hoi-preprocess pair (full ball, the revolution alignment). The raw meshes are what every
  raw-surface metric uses.
expect: >
  The hand on the bowl maps to the mug at the same share of its height (about 0.063 m); the
  fingertips keep their distance to the real mug within 3 mm and no finger enters it by more
  than 2 mm.
pair_spec: ../../config/pairs/rpt_wine_glass_to_ycb_mug.yaml
motion: {procedural: grasp, params: {height: 0.246, bottom_radius: 0.048, top_radius: 0.048,
                                     grasp_height: 0.19, slide: 0.01}}
source_pose: [0, 0, 0, 0]
preset: hand-glass
contact_distance: 0.01
view: [20, -60]
