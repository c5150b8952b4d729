# Colour calibration: one YMP region per class (Y of YUV; M, P = modulus, phase in degrees of (U-128, V-128)).

version: 1
colour_range: studio
ball_class: ball
allow_overlap: false
classes:
  blue: {y: [46, 80], m: [41, 69], p: [326, 344]}
  yellow: {y: [144, 194], m: [49, 106], p: [154, 168]}
  field: {y: [71, 109], m: [31, 57], p: [226, 248]}
  ball: {y: [25, 241], m: [26, 124], p: [125, 147]}
  obstacle: {y: [20, 50], m: [0, 13], p: [0, 360]}
  line: {y: [172, 236], m: [0, 24], p: [0, 360]}
