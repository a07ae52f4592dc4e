name: real_chairs_a_to_d
title: "Real chairs: AWS dining chair A → cantilever chair D (raw meshes)"
kind: chair
requires_data: true
description: >
  The scripted sit-down (seat 0.40 m, ChairA's documented seat height) on the AWS RoboMaker
  dining chair A, retargeted onto the cantilever "S" chair D through the whole raw-mesh
  pipeline (hoi-preprocess pair: import, clean, correspond, build-map). This pair now comes
  out fold-free (docs/preprocess.md, "Which pairs work"); the run still passes --allow-folds, so a map that
  misses its budget on a loaded machine is used as it is and its inverted tets are reported.
expect: >
  Honest numbers on a map between dissimilar chairs: NICP leaves centimetres of residual, so
  contacts and penetration may be worse than on the template pairs; the map's figures
  (inverted tets, residuals) are in "Setup".
pair_spec: ../../config/pairs/aws_chairA_to_chairD.yaml
source_seat_height: 0.40   # SOURCES.md: seat ≈ 40 cm
target_seat_height: 0.39   # SOURCES.md: seat ≈ 38–40 cm
motion: {procedural: sit, params: {seat_height: 0.40}}
source_pose: [0, 0, 0, 0]
preset: chair
