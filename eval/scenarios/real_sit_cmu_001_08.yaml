name: real_sit_cmu_001_08
title: "Real sit, CMU 001_08 seated phase (high playground seat, legs dangling) → a 0.75 m bar stool"
kind: chair
requires_data: true
description: >
  CMU subject 1, trial 8 on Reallusion's CC_Base rig (`cmu_iclone_cc/001_08.bvh`, 60 fps,
  1305 frames, centimetres): the subject climbs onto playground equipment, sits on it with the
  legs dangling, rocks back and lowers himself to the ground. The clip's floor is not at y = 0
  (the root starts near 0); it is taken as the 5th percentile of each frame's lowest joint
  (floor_height: auto) and the source object stands on it. The seated phase is looked for in
  frames 700–1110 only (seat_window; the lowest pelvis of the whole clip is lying on the ground
  at the end), and a template chair is placed under it by the seat-under-pelvis rule; the
  derived seat is about 1.6 m above the floor, the equipment's height. The playground
  equipment itself is not in the data: the template chair stands in for its seat. Retargeted
  onto a template chair with a 0.75 m seat (bar-stool height), standing at the same place.
expect: >
  The seated hips come down with the seat (about 0.9 m) and keep their height above it; the
  dangling legs are carried down by the map and must fold or swing within the 0.75 m under
  the seat; the copy floats 0.9 m above the stool.
source: {template: chair}          # seat height derived from the clip
target: {template: chair, params: {seat_height: 0.75}}
motion: {file: $HOI_DATA/motions/cmu_iclone_cc/001_08.bvh}
seat_window: [700, 1110]
floor_height: auto
source_pose: seat-under-pelvis
preset: chair
