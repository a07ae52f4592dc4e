# Pair spec (hoi-preprocess pair) for eval/scenarios/real_sit_143_18_sofa_to_sofa03.yaml: the
# AWS one-seat armchair SofaB onto the Poly Haven 3-seat sofa 03 (124 open pieces, "messy" in
# SOURCES.md), both from ../shared/data (not in this repository; paths relative to this file).
# SofaB as in aws_sofaB_to_stool.yaml (turned to face +Z; units 0.01, the file's centimetres,
# which the scenario scales); sofa 03 is glTF (metres, Y up) and already
# faces +Z (its back cushions at -Z).
version: 1
source:
  mesh: ../../../shared/data/objects/chairs/aws_SofaB_01/aws_SofaB_01_visual.dae
  units: 0.01     # the COLLADA file is in centimetres (its <unit meter="0.01">)
  placement: {center: true, yaw_deg: -90}
target:
  mesh: ../../../shared/data/objects/sofas/polyhaven_sofa_03/sofa_03_1k.gltf
floor: true
