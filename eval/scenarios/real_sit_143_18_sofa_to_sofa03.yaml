name: real_sit_143_18_sofa_to_sofa03
title: "Real sit, CMU 143_18 on the AWS armchair SofaB → Poly Haven 3-seat sofa 03 (raw meshes, folded map)"
kind: chair
requires_data: true
description: >
  CMU 143_18 (subject 143 sits down and gets up twice, 30 fps copy) placed on the real AWS
  one-seat armchair SofaB, exactly as in real_sit_143_18_sofa_to_stool (the armchair scaled by
  0.387 / 0.437 so that its seat is where the seated hips imply, its seat centre under the
  hips), and retargeted onto the middle seat of the Poly Haven 3-seat sofa 03 (2.73 m wide,
  124 open pieces, loose cushions) through hoi-preprocess pair --allow-folds. The sofa's seat
  cushion crown under the middle seat is 0.567 m high (measured on the imported mesh: the
  surface straight below points 0.05–0.15 m in front of its centre). The map keeps inverted
  tets (issue 3); the count and the correspondence residuals are in "Setup".
expect: >
  The avatar's seated hips rise by about 0.18 m with the higher cushions while the feet stay
  on the floor; the copy sinks into them. The one-seat armchair has to be stretched to a
  2.7 m sofa by the correspondence, so I2 may resemble the sofa only loosely; the seat under
  the avatar is measured on I2 and reported next to the sofa's own.
pair_spec: ../../config/pairs/aws_sofaB_to_polyhaven_sofa_03.yaml
source_seat_height: 0.437   # measured on the imported SofaB (before scaling)
source_seat_centre_z: 0.06  # measured on the imported SofaB (before scaling)
scale_source_to_seat: true
target_seat_height: 0.567   # sofa 03: the surface straight below the middle seat, 0.05-0.15 m in front of its centre (cushion crown; area-weighted upward faces 0.543 m)
motion: {file: $HOI_DATA/motions/cmu_sit/143_18_30fps.bvh}
source_pose: seat-under-pelvis
preset: chair
