name: real_squat_hdm05_bd
title: "Real squat, HDM05 bd squat1Reps → a stool of the squat's depth, retargeted onto a 0.45 m stool"
kind: chair
requires_data: true
description: >
  One deep squat (HDM05 actor bd, `HDM_bd_squat1Reps_001_120.amc` with `HDM_bd.asf`, 120 fps,
  140 frames): stand, bend the knees fully (heels come up), stand. There is no seat in the
  capture and the person touches nothing but the floor. To give the retargeter an object, a
  low stool (the template chair with a 5 cm back) is placed under the lowest phase of the
  squat by the seat-under-pelvis rule: over the frames where the pelvis is within 3 cm of its
  lowest, the hip joints are put 0.09 m above the seat top, i.e. the squat's bottom is read as
  touching a stool of that height. The clip is retargeted onto the same stool with a 0.45 m
  seat. So this scenario measures how a squat-to-stand becomes a sit-to-stand on a higher
  stool; its contacts with the source stool exist only by construction of the placement,
  during the bottom of the squat (the hips come within the contact distance of the seat).
expect: >
  The avatar's lowest pelvis rises with the stool (by the seat difference) while the feet stay
  on the floor; the copy's hips end inside the higher stool. Outside the bottom phase no joint
  is near the stool, so the contact error there is about the feet on the floor only.
source: {template: chair, params: {back_height: 0.05}}    # seat height derived from the clip
target: {template: chair, params: {seat_height: 0.45, back_height: 0.05}}
motion: {file: $HOI_DATA/motions/hdm05/HDM_bd_squat1Reps_001_120.amc,
         skeleton: $HOI_DATA/motions/hdm05/HDM_bd.asf, joint_map: asf}
source_pose: seat-under-pelvis
preset: chair
