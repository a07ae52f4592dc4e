# Template chair (seat 0.45 m) -> a lower chair (seat 0.40 m): the basic case.
name: chair_lower
title: "Chair → lower chair (seat 0.45 → 0.40 m)"
kind: chair
description: >
  The scripted sit-down (SMPL-22, 1.75 m, feet planted) on a template chair with a 0.45 m seat,
  retargeted onto the same template with a 0.40 m seat. Both chairs share one triangulation,
  so build-map gives the spatial map directly.
expect: >
  The avatar sits 5 cm lower with its hips on the target seat; the copy floats 5 cm above it;
  the no-IK joints follow the map but bones stretch.
source: {template: chair, params: {seat_height: 0.45}}
target: {template: chair, params: {seat_height: 0.40}}
motion: {procedural: sit, params: {seat_height: 0.45}}
source_pose: [0, 0, 0, 0]
preset: chair
