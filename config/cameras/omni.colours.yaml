# Colour calibration: one YMP region per class (Y of YUV; M, P = modulus, phase in degrees of (U-128, V-128)).

version: 1
colour_range: studio
ball_class: ball
allow_overlap: false
classes:
  field: {y: [58, 100], m: [24, 52], p: [227, 251]}
  line: {y: [161, 234], m: [0, 25], p: [0, 360]}
  ball: {y: [45, 222], m: [28, 130], p: [126, 142]}
  obstacle: {y: [20, 50], m: [0, 12], p: [0, 360]}
  yellow: {y: [161, 193], m: [80, 104], p: [153, 167]}
  blue: {y: [50, 81], m: [40, 69], p: [326, 344]}
