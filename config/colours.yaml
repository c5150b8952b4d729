# Colour calibration (YMP): one region per class. y = Y of YUV [0, 255]; m = modulus of
# (U-128, V-128) [0, 182]; p = its phase in degrees [0, 360], a range with from > to wraps through 0.
# Classes: ball, field, line, blue, yellow, obstacle, cyan, magenta. Regions must not overlap unless
# allow_overlap is true or a class lists the other under overlaps.
version: 1
allow_overlap: false
classes:
  ball:     { y: [40, 230], m: [60, 182], p: [105, 145] }
  field:    { y: [40, 180], m: [25, 110], p: [215, 265] }
  line:     { y: [190, 255], m: [0, 20], p: [0, 360] }
  blue:     { y: [25, 160], m: [40, 182], p: [310, 355] }
  yellow:   { y: [120, 255], m: [50, 182], p: [148, 175] }
  obstacle: { y: [0, 60], m: [0, 20], p: [0, 360] }
