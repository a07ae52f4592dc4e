# Pair spec (hoi-preprocess pair) for eval/scenarios/real_glass_mug_to_wine.yaml: the YCB 025
# mug (a real scan, centimetres, Z up) onto the rpt wine glass (decimetres, Y up), both from
# ../shared/data (not in this repository; paths relative to this file). Units and up axes as
# tests/preprocess/pair_real_test.sh. The mug's handle points along the file's +X; it is turned
# to -Z (yaw 90°), away from the procedural hand, which grasps from +Z with the thumb at -X,
# and the mug body's axis (1.2 cm from the bounding-box centre, towards the side opposite the
# handle, measured on the imported scan) is moved onto the origin. Both are solids of
# revolution: the revolution alignment, without the non-rigid stage (docs/preprocess.md, "Pair spec").
version: 1
source:
  mesh: ../../../shared/data/objects/glasses/ycb_025_mug/textured.obj
  units: 0.01
  up: z
  placement: {center: true, yaw_deg: 90, translation: [0, 0, -0.012]}
target:
  mesh: ../../../shared/data/objects/glasses/rpt_wine_glass/wine_glass.obj
  units: 0.1
  up: y
floor: false
correspond: {alignment: revolution, nonrigid: false}
