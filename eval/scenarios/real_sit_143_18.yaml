name: real_sit_143_18
title: "Real sit, CMU 143_18 (chair height, sits twice) → template chair with a 0.32 m seat"
kind: chair
requires_data: true
description: >
  CMU subject 143, trial 18: two sit-down/get-up cycles on a chair-height seat (30 fps copy in
  ../shared/data). A template chair is placed under the seated pelvis (the longest seated
  run; "Setup" gives the rule and numbers) and the clip is retargeted onto a lower template
  chair (0.32 m seat) at the same place.
expect: >
  The avatar sits lower on both sits; the copy hovers above the lower seat.
source: {template: chair}
target: {template: chair, params: {seat_height: 0.32}}
motion: {file: $HOI_DATA/motions/cmu_sit/143_18_30fps.bvh}
source_pose: seat-under-pelvis
preset: chair
