# Pair spec (hoi-preprocess pair) for eval/scenarios/real_chairs_a_to_d.yaml: the AWS RoboMaker
# dining chair A onto the cantilever chair D, both from ../shared/data (not in this repository;
# paths relative to this file). Placement as tests/preprocess/pair_real_test.sh: the AWS
# models face along X, turned to face +Z.
version: 1
source:
  mesh: ../../../shared/data/objects/chairs/aws_ChairA_01/aws_ChairA_01_visual.dae
  placement: {center: true, yaw_deg: 90}
target:
  mesh: ../../../shared/data/objects/chairs/aws_ChairD_01/aws_ChairD_01_visual.dae
  placement: {center: true, yaw_deg: -90}
floor: true
