name: real_sit_143_18_sofa_to_stool
title: "Real sit, CMU 143_18 on the AWS armchair SofaB → Poly Haven wooden stool (raw meshes)"
kind: chair
requires_data: true
description: >
  CMU 143_18 (subject 143 sits down and gets up twice, 30 fps copy) placed on the real AWS
  one-seat armchair SofaB and retargeted onto the real Poly Haven painted wooden stool, through
  the whole raw-mesh pipeline (hoi-preprocess pair --allow-folds: import, clean, correspond,
  build-map). Placement of the source seat under the person: the seated phase (pelvis within
  3 cm of its lowest) gives the hip joints' mean; the seat top is put 0.09 m below it (seat
  height 0.387 m), the seat centre 0.02 m in front of it, the front along the pelvis's facing,
  as for the template chairs. SofaB's seat top is 0.437 m (measured on the imported mesh:
  area-weighted height of its upward faces near 0.44 m; SOURCES.md says ≈ 44 cm), so the
  armchair is scaled uniformly by 0.387 / 0.437 (its units in a copy of the pair spec) to put
  the seat where the person sits; its seat centre lies 0.06 m in front of the bounding-box
  centre (midway between the back's front face at z = −0.24 m and the front at +0.36 m,
  measured before scaling), so the armchair's origin goes that far (scaled) behind it. The
  stool's seat top is 0.574 m (measured the same way; SOURCES.md: 0.58 m). The map keeps
  inverted tets (issue 3); the count and the correspondence residuals are in "Setup".
expect: >
  The avatar's seated hips rise by about 0.19 m with the stool while the feet stay on the
  floor; the copy sinks into the stool. The stool's cleaned surface is far from the raw stool
  (its stretchers close only at a large offset), and I2 is a folded deformation of the
  armchair, so contact figures measure the retargeter on that map, not on the stool itself.
pair_spec: ../../config/pairs/aws_sofaB_to_stool.yaml
source_seat_height: 0.437   # measured on the imported SofaB (before scaling)
source_seat_centre_z: 0.06  # measured on the imported SofaB (before scaling)
scale_source_to_seat: true
target_seat_height: 0.574   # measured on the imported stool
motion: {file: $HOI_DATA/motions/cmu_sit/143_18_30fps.bvh}
source_pose: seat-under-pelvis
preset: chair
