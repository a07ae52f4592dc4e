# Pair spec (hoi-preprocess pair) for eval/scenarios/real_sit_143_18_sofa_to_stool.yaml: the AWS
# RoboMaker one-seat armchair SofaB onto the Poly Haven painted wooden stool, both from
# ../shared/data (not in this repository; paths relative to this file). SofaB faces along X
# (back at -X) and is turned to face +Z, as in tests/preprocess/pair_real_test.sh. The source's
# units are explicit because the scenario scales them so that the seat comes to the height CMU
# 143_18's seated pelvis implies (the evaluation, eval/scenarios.py, writes the scaled copy): 0.01, the COLLADA
# file's own unit (centimetres), times the scale.
version: 1
source:
  mesh: ../../../shared/data/objects/chairs/aws_SofaB_01/aws_SofaB_01_visual.dae
  units: 0.01     # the COLLADA file is in centimetres (its <unit meter="0.01">)
  placement: {center: true, yaw_deg: -90}
target:
  mesh: ../../../shared/data/objects/chairs/polyhaven_painted_wooden_stool/painted_wooden_stool_1k.gltf
floor: true
