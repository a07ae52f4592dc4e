name: real_sit_75_17
title: "Real sit, CMU 75_17 (low seat) → template chair with a 0.45 m seat"
kind: chair
requires_data: true
description: >
  A real sit-down and stand-up (CMU subject 75, trial 17; 30 fps copy in ../shared/data) on a
  low seat. The clip has no seat geometry, so a template chair is placed under the seated
  pelvis (see "Setup" for the rule and the derived numbers) and the sit is retargeted onto a
  template chair of ordinary height (0.45 m seat) standing at the same place.
expect: >
  The avatar's seated hips rise with the seat (about 0.2 m) while the feet stay on the floor,
  so the knees open; the copy sinks into the target seat.
source: {template: chair}          # seat height derived from the clip
target: {template: chair, params: {seat_height: 0.45}}
motion: {file: $HOI_DATA/motions/cmu_sit/75_17_30fps.bvh}
source_pose: seat-under-pelvis
preset: chair
