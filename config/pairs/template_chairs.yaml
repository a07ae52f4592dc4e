# Pair spec: two procedural template chairs (hoi-preprocess template chair ...), the pair the
# daemon's admin RPC registers from meshes in its tests. Relative mesh paths resolve against
# this file's directory. Every field and its default: docs/preprocess.md, "Pair spec".
#
#   hoi-preprocess template chair --out template_source.obj --resolution 1
#   hoi-preprocess template chair --out template_target.obj --resolution 1
#   hoi-preprocess pair --spec template_chairs.yaml --out chairs.hoimap --report chairs.json
#
# Two copies of one chair give a fold-free map (exit 0; about 8 s). A different target chair
# (say --seat-height 0.42) does too (about 20 s): the harmonic map's inverted tets are removed
# by the fold-free stage, I2 giving way by at most a few millimetres (docs/preprocess.md,
# "Which pairs work").
version: 1
source:
  mesh: template_source.obj
  units: 1            # the template writes metres
  up: y
  placement: auto     # centred on the floor (the template already is)
target:
  mesh: template_target.obj
  units: 1
  up: y
  placement: auto
floor: true           # chairs stand on the floor: the interaction space is a half ball
landmarks: []         # none: bounding boxes + rigid ICP align the two
clean:
  resolution: 48      # the templates are simple; 48 cells along the longest side suffice
  target_vertices: 1500
map:
  quality: 1.6
  untangle_time_limit_s: 40
