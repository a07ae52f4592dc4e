name: chair_wide
title: "Chair → wide chair (seat width 0.46 → 0.90 m; paper Fig. 14 failure case)"
kind: chair
description: >
  The scripted sit-down onto a chair twice as wide (0.90 m). The paper's Fig. 14: the spatial
  map stretches the space over the seat sideways, so the mapped hips and knees spread apart and
  the avatar straddles; what IK does with it is measured, not assumed.
expect: >
  Mapped joints spread with the seat; the avatar must keep its bone lengths, so either the
  contacts or the pose give way. Look at the direction error, the key frames and the contact rows.
source: {template: chair, params: {seat_height: 0.45}}
target: {template: chair, params: {seat_height: 0.45, seat_width: 0.90}}
motion: {procedural: sit, params: {seat_height: 0.45}}
source_pose: [0, 0, 0, 0]
preset: chair
view: [10, 70]  # from the front-left: the width shows
