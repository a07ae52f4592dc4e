name: chair_reclined
title: "Chair → reclined chair (back 0.12 → 0.5 rad; paper Fig. 6, balance)"
kind: chair
description: >
  The scripted sit-down onto a chair whose back reclines 0.5 rad (29°) instead of 0.12 rad, with
  a slightly lower (0.42 m) and deeper seat — the paper's Fig. 6 case, where following the map
  alone tilts the upper body back with the warped space behind the seat and the balance term
  Eb has to keep the centre of mass over the support.
expect: >
  The balance agreement row (balanced source frames whose avatar is balanced by the same
  geometric rule) and the direction error show what the map does to the trunk.
source: {template: chair, params: {seat_height: 0.45}}
target: {template: chair, params: {seat_height: 0.42, back_angle: 0.5, seat_depth: 0.48}}
motion: {procedural: sit, params: {seat_height: 0.45}}
source_pose: [0, 0, 0, 0]
preset: chair
# Ablation: the same solve without the balance term, to see what Eb does here.
variants:
  - name: ours-no-balance
    label: "ours without Eb (λb = 0)"
    color: tab:green
    args: [--weights, "1.3,1.0,0.9,0"]
