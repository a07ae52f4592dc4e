name: real_glass_template_to_wine
title: "Template glass → the real rpt wine glass's bowl (procedural MANO grasp, raw target)"
kind: glass
requires_data: true
description: >
  The procedural MANO-16 grasp on a template glass of the wine glass's height and bowl radius
  (0.246 m, 0.048 m) at 0.19 m up, retargeted onto the real rpt wine glass through
  hoi-preprocess pair with the template as the source mesh (full ball, the revolution
  alignment).
expect: >
  The hand on the template's straight side lands on the real bowl at the same height, the
  fingertips within 3 mm of their (zero) distance, no finger deeper than 2 mm.
source: {template: glass, params: {height: 0.246, bottom_radius: 0.048, top_radius: 0.048}}
pair_spec: ../../config/pairs/ycb_mug_to_rpt_wine_glass.yaml
motion: {procedural: grasp, params: {height: 0.246, bottom_radius: 0.048, top_radius: 0.048,
                                     grasp_height: 0.19, slide: 0.01}}
source_pose: [0, 0, 0, 0]
preset: hand-glass
contact_distance: 0.01
view: [20, -60]
