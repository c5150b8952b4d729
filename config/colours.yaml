# Colour calibration (YMP): one region per class. y = Y of YUV [0, 255]; m = modulus of
# (U-128, V-128) [0, 182]; p = its phase in degrees [0, 360], a range with from > to wraps through 0.
# Classes: ball, field, line, blue, yellow, obstacle, cyan, magenta. Regions must not overlap unless
# allow_overlap is true or a class lists the other under overlaps.
version: 1
allow_overlap: false
classes:
  # Calibrated for the synthetic field's palette (BT.601 studio range): ball Y 132 M 101 P 132,
  # carpet Y 94 M 44 P 239, lines Y 218 M 0, blue Y 70 M 69 P 337, yellow Y 184 M 91 P 164,
  # robots Y 38 M 1; shading, illumination gradient and vignetting scale Y - 16 and M by 0.4..1.15.
  ball:     { y: [30, 230], m: [28, 182], p: [110, 148] }
  field:    { y: [30, 170], m: [14, 110], p: [205, 275] }
  line:     { y: [150, 255], m: [0, 6], p: [0, 360] }
  blue:     { y: [15, 170], m: [18, 182], p: [300, 5] }
  yellow:   { y: [60, 255], m: [25, 182], p: [152, 185] }
  obstacle: { y: [0, 75], m: [0, 12], p: [0, 360] }
