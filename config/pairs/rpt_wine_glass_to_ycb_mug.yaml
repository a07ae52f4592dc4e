# Pair spec (hoi-preprocess pair) for eval/scenarios/real_glass_wine_to_mug.yaml: the rpt wine
# glass (decimetres, Y up) onto the YCB 025 mug (a real scan, centimetres, Z up), the reverse of
# ycb_mug_to_rpt_wine_glass.yaml, with the same units, up axes and the mug's placement (handle
# turned to -Z, away from the procedural hand; the mug body's axis on the origin). Both are
# solids of revolution: the revolution alignment, without the non-rigid stage.
version: 1
source:
  mesh: ../../../shared/data/objects/glasses/rpt_wine_glass/wine_glass.obj
  units: 0.1
  up: y
target:
  mesh: ../../../shared/data/objects/glasses/ycb_025_mug/textured.obj
  units: 0.01
  up: z
  placement: {center: true, yaw_deg: 90, translation: [0, 0, -0.012]}
floor: false
correspond: {alignment: revolution, nonrigid: false}
