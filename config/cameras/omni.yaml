%YAML:1.0
---
# Omni (floor-looking) camera of the robot at 320x240: the floor around the robot, about 1 m of
# range at the image's half height. OpenCV calibration-file format (camera_matrix: centre cx, cy
# and the scale used to normalise distortion; distortion_coefficients: zero here, the radial map
# holds lens and mirror) plus the radial distance map: ground distance (m) at image radius (px)
# from the centre, interpolated linearly. forward_angle_deg: image direction of the robot's
# forward axis, counter-clockwise from image up.
camera_name: omni
camera_type: omni
calibration_time: "2026-12-12 (synthetic reference mapping, matches the simulator)"
image_width: 320
image_height: 240
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 160., 0., 159.5, 0., 160., 119.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
pose:
   height_m: 0.8
radial_map:
   radius_px: [ 0., 20., 40., 60., 80., 100., 120., 140., 160., 180., 200., 220. ]
   distance_m: [ 0., 0.135, 0.28, 0.435, 0.6, 0.775, 0.96, 1.155, 1.36, 1.575, 1.8, 2.035 ]
   forward_angle_deg: 0.
# Vision keys (linux_side/vision/camera_vision.hpp): the range the camera delivers (V4L2 YUYV:
# studio), this camera's colour calibration and self mask (both made by reflex-calibrate; paths
# relative to this file) and the obstacle scan's geometry (centre as fractions of width, height;
# radii as fractions of the height; angles from image up, clockwise; an obstacle is at least min_run
# long along a ray and min_width wide across it, both fractions of the height, and is whatever is
# not free: not within free_margin [Y, M, P degrees] of the field, line or ball regions; pixels within
# mask_margin of the self mask are not scanned; with geometry, an obstacle's foot is within
# max_distance_m).
colour_range: studio
colours: omni.colours.yaml
self_mask: omni.mask.png
obstacle_scan:
   centre: [ 0.5, 0.5 ]
   radius: [ 0.08, 0.48 ]
   angles_deg: [ -180., 180. ]
   rays: 64
   sectors: 16
   min_run: 0.025
   min_width: 0.0125
   max_distance_m: 0.
   obstacle: not_free
   free_classes: [ field, line, ball ]
   free_margin: [ 24, 12, 20 ]
   mask_margin: 0.005
   obstacle_classes: [ obstacle ]
# The ball detector's tunables (linux_side/vision/ball_detector.hpp BallParams; omitted keys keep
# their defaults). Sizes are relative to the size a ball has at each image position (from this
# camera's geometry) or in metres, so they hold at any resolution.
ball_search:
   max_distance_m: 12.0     # no ball is searched for farther away on the floor (0 = no limit)
   min_radius_px: 1.5       # nor where it would be smaller than this (what the sensor resolves)
   stand_gap_m: 0.4         # carpet, a line, a robot or a goal within this far below its foot
   min_score: 0.22          # the score a candidate needs (tracked: track_score of it)
   tiny_radius_px: 3.0      # below this expected radius a ball's shape says little...
   tiny_min_score: 0.45     # ...so it needs this score, easing to min_score at twice that radius
   max_candidates: 8        # fine looks per frame
   enough_score: 0.9        # a candidate scoring this ends the search (1 = every candidate is looked at)
   max_pixels_fraction: 0.25  # hard cap on pixels read per frame (reported when hit)
   denoise_sigma: 7.0       # sensor noise (grey levels) from which 2x2 blocks are classified
   blend_min_share: 0.4     # ball-carpet mixes with this share of the ball's chroma grow a blob (0 = off)
   blend_min_m: 0.8         # ...from this share of the ball class's lowest M
