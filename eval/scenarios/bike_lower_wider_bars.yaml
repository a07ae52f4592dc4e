name: bike_lower_wider_bars
title: "Bike → bike with 5 cm lower, 12 cm wider handlebars (scripted ride)"
kind: bike
description: >
  The scripted ride on the default template bike, retargeted onto the same template with the
  grips 5 cm lower (0.89 m) and the bar 12 cm wider (0.70 m); the paper's bike weights.
expect: >
  The arms reach down and out to the new grips (hands within 1 cm); the feet stay on the pedals
  and the hips on the saddle, which did not move.
source: {template: bike, params: {}}
target: {template: bike, params: {handlebar_height: 0.89, handlebar_width: 0.70}}
motion: {procedural: ride, params: {cadence: 70, seconds: 3}}
source_pose: [0, 0, 0, 0]
preset: bike
