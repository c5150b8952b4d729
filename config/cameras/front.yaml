%YAML:1.0
---
# Front camera of the robot: ~106 deg horizontal field of view webcam lens at 320x240, 0.8 m above
# the floor, tilted 25 deg down. OpenCV calibration-file format (cv::FileStorage, as OpenCV's
# calibration tools write it: camera_matrix, distortion_coefficients k1 k2 p1 p2 k3) plus the
# mount pose. Other resolutions of the same aspect ratio scale the intrinsics.
camera_name: front
camera_type: perspective
calibration_time: "2026-12-12 (synthetic reference lens, matches the simulator)"
image_width: 320
image_height: 240
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 160.6, 0., 160.7, 0., 160.6, 118.9, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.30, 0.09, 0.0008, -0.0005, 0.0 ]
avg_reprojection_error: 0.0
pose:
   height_m: 0.8
   tilt_deg: 25.0
   yaw_deg: 0.0
   forward_m: 0.0
   left_m: 0.0
# Vision keys (linux_side/vision/camera_vision.hpp): the range the camera delivers (V4L2 YUYV:
# studio), this camera's colour calibration and self mask (both made by reflex-calibrate; paths
# relative to this file) and the obstacle scan's geometry (centre as fractions of width, height;
# radii as fractions of the height; angles from image up, clockwise; an obstacle is at least min_run
# long along a ray and min_width wide across it, both fractions of the height, and is whatever is
# not free: not within free_margin [Y, M, P degrees] of the field, line or ball regions; pixels within
# mask_margin of the self mask are not scanned; with geometry, an obstacle's foot is within
# max_distance_m).
colour_range: studio
colours: front.colours.yaml
self_mask: front.mask.png
obstacle_scan:
   centre: [ 0.5, 1.0 ]
   radius: [ 0.05, 0.95 ]
   angles_deg: [ -80., 80. ]
   rays: 48
   sectors: 12
   min_run: 0.025
   min_width: 0.0125
   max_distance_m: 3.0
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
