name: real_glass_template_to_mug
title: "Template glass → the real YCB mug (procedural MANO grasp, raw target)"
kind: glass
requires_data: true
description: >
  The procedural MANO-16 grasp on a template glass of the mug's size (height 0.081 m, radius
  0.041 m), retargeted onto the real YCB 025 mug scan through hoi-preprocess pair with the
  template as the source mesh (full ball, the revolution alignment). The grasp's fingertips
  touch the template exactly, so the raw-surface figures measure how the real mug is reached.
expect: >
  The fingertips keep their (zero) distance to the real mug within 3 mm; no finger enters it by
  more than 2 mm.
source: {template: glass, params: {height: 0.081, bottom_radius: 0.041, top_radius: 0.041}}
pair_spec: ../../config/pairs/rpt_wine_glass_to_ycb_mug.yaml
motion: {procedural: grasp, params: {height: 0.081, bottom_radius: 0.041, top_radius: 0.041,
                                     grasp_height: 0.04, slide: 0.01}}
source_pose: [0, 0, 0, 0]
preset: hand-glass
contact_distance: 0.01
view: [20, -60]
