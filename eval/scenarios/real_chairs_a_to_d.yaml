name: real_chairs_a_to_d
title: "Real chairs: AWS dining chair A → cantilever chair D (raw meshes, folded map)"
kind: chair
requires_data: true
description: >
  The scripted sit-down (seat 0.40 m, ChairA's documented seat height) on the AWS RoboMaker
  dining chair A, retargeted onto the cantilever "S" chair D through the whole raw-mesh
  pipeline (hoi-preprocess pair: import, clean, correspond, build-map). Today that pipeline
  leaves inverted tets on every real pair (README "Which pairs work"); the map is written with
  --allow-folds and used as it is, so this report shows what a folded map does to the avatar.
expect: >
  Honest numbers on a map with folds: contacts and penetration may be worse than on the
  template pairs; the map's inverted-tet count is in "Setup".
pair_spec: pairs/aws_chairA_to_chairD.yaml
source_seat_height: 0.40   # SOURCES.md: seat ≈ 40 cm
target_seat_height: 0.39   # SOURCES.md: seat ≈ 38–40 cm
motion: {procedural: sit, params: {seat_height: 0.40}}
source_pose: [0, 0, 0, 0]
preset: chair
