name: glass_taller
title: "Glass → taller, thinner glass (procedural MANO-16 grasp)"
kind: glass
description: >
  A MANO-16 hand closes its fingers on a template glass (height 0.14 m, radii 0.03/0.04 m)
  and slides up and down it; retargeted onto a taller, thinner glass (0.18 m, radii
  0.026/0.033 m) through a full-ball map with the paper's hand-glass weights (no balance, no
  floor). Contact distance 1 cm: a fingertip within 1 cm of the source glass is in contact.
expect: >
  The copied hand's fingertips hang 0.7-1 cm off the thinner glass; ours keep each
  fingertip's distance to the glass.
source: {template: glass, params: {height: 0.14, bottom_radius: 0.03, top_radius: 0.04}}
target: {template: glass, params: {height: 0.18, bottom_radius: 0.026, top_radius: 0.033}}
motion: {procedural: grasp, params: {height: 0.14, bottom_radius: 0.03, top_radius: 0.04}}
source_pose: [0, 0, 0, 0]
preset: hand-glass
contact_distance: 0.01
