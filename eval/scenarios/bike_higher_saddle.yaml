name: bike_higher_saddle
title: "Bike → bike with a 3 cm higher saddle and a 4 cm longer reach (scripted ride)"
kind: bike
description: >
  The scripted SMPL-22 ride (70 rpm, 3 s: hips over the saddle, wrists at the grips, the balls
  of the feet on the pedals through the crank circle) on the default template bike (saddle top
  0.86 m, grips 0.45 m ahead of the crank, 0.94 m high), retargeted onto the same template with
  the saddle 3 cm higher and the grips 4 cm further forward; the paper's bike weights. Both bikes
  share one triangulation, so build-map gives the map directly.
expect: >
  Ours keeps the hands on the grips within 1 cm, the feet on the pedals within 1.5 cm through the
  crank cycle and the hips as high above the saddle as the person's within 2 cm; the copy sits 3
  cm into the saddle and reaches 4 cm short of the grips.
source: {template: bike, params: {}}
target: {template: bike, params: {saddle_height: 0.89, reach: 0.49}}
motion: {procedural: ride, params: {cadence: 70, seconds: 3}}
source_pose: [0, 0, 0, 0]
preset: bike
