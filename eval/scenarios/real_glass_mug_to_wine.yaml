name: real_glass_mug_to_wine
title: "Real vessels: procedural MANO grasp on the YCB mug → rpt wine glass (raw meshes, revolution alignment)"
kind: glass
requires_data: true
description: >
  The procedural MANO-16 grasp (the fingers close on a template glass of the mug's size:
  height 0.081 m, radius 0.041 m, measured on the imported YCB scan; grasp centred 0.04 m up,
  sliding ±1 cm) is played on the real YCB 025 mug scan and retargeted onto the rpt wine glass
  (0.246 m tall, bowl 0.10 m) through the raw-mesh pipeline (hoi-preprocess pair, full ball,
  the revolution alignment: the mug's radius profile onto the glass's, smoothed). The mug's handle is turned away from the hand. No real hand motion exists in
  the data (SOURCES.md "Gaps"), so the grasp is scripted on a cylinder standing in for the
  mug's body; the scan's real surface is what the map and every metric use.
expect: >
  A fold-free full-ball map between very different vessels: the mug's height maps onto the
  glass's height and its radius onto the glass's smoothed profile, so the grasp at 0.04 m
  (half the mug's height) lands at half the glass's height, near the bottom of the bowl;
  the residuals are in "Setup".
pair_spec: ../../config/pairs/ycb_mug_to_rpt_wine_glass.yaml
motion: {procedural: grasp, params: {height: 0.081, bottom_radius: 0.041, top_radius: 0.041,
                                     grasp_height: 0.04, slide: 0.01}}
source_pose: [0, 0, 0, 0]
preset: hand-glass
contact_distance: 0.01
view: [20, -60]
