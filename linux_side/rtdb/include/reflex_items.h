/* reflex's own RTDB items: what the vision pipeline writes (ball, goals, posts, field lines,
 * obstacles, vision health). Plain C, fixed size, no pointers, explicit padding: the same bytes in
 * C and C++, in every process and on the wire of the team bridge. Sizes are static_asserted. */
#ifndef REFLEX_ITEMS_H
#define REFLEX_ITEMS_H

#include <stdint.h>

#ifdef __cplusplus
#define REFLEX_STATIC_ASSERT(c, m) static_assert(c, m)
extern "C" {
#else
#define REFLEX_STATIC_ASSERT(c, m) _Static_assert(c, m)
#endif

/* Cameras (the paper's front and omni cameras). */
#define REFLEX_CAMERA_FRONT 0
#define REFLEX_CAMERA_OMNI 1

/* Capacities. Changing one changes the item sizes: regenerate tables and bump nothing else. */
#define REFLEX_MAX_LINE_POINTS 128
#define REFLEX_OBSTACLE_SECTORS 36
#define REFLEX_MAX_VISION_TASKS 16
#define REFLEX_TASK_NAME_LEN 16
#define REFLEX_MAX_VISION_CAMERAS 4

/* Distances are metres in the robot frame (x forward, y left), image coordinates pixels,
 * angles radians (counter-clockwise, 0 = forward). */

/* BALL: the ball as one camera's tracker last saw it. */
typedef struct ReflexBall {
  uint64_t frame_seq;   /* frame the result was computed from */
  int32_t found;        /* 1: seen in that frame; 0: not seen (other fields keep the last sighting) */
  int32_t camera;       /* REFLEX_CAMERA_* */
  float image_x;        /* px, centre */
  float image_y;
  float radius_px;
  float ground_x;       /* m */
  float ground_y;
  float distance_m;
  float confidence;     /* 0..1 */
  uint32_t reserved;
} ReflexBall;
REFLEX_STATIC_ASSERT(sizeof(ReflexBall) == 48, "ReflexBall layout");

/* One goal (or one post) as seen by the front/omni camera. */
typedef struct ReflexGoal {
  int32_t found;
  int32_t camera;
  float image_x;        /* px, centre of the goal mouth (or post base) */
  float image_y;
  float ground_x;       /* m */
  float ground_y;
  float distance_m;
  float bearing_rad;
  float width_rad;      /* apparent angular width */
  float confidence;
} ReflexGoal;
REFLEX_STATIC_ASSERT(sizeof(ReflexGoal) == 40, "ReflexGoal layout");

/* A post has the shape of a goal (one tracker each: BPost, YPost). */
typedef ReflexGoal ReflexPost;

/* GOALS / POSTS: both colours in one item, for a single writer that merges the trackers' results
 * (a world-state process). config/rtdb.conf gives each tracker its own ReflexGoal item instead,
 * because every RTDB item has exactly one producer. */
typedef struct ReflexGoals {
  uint64_t frame_seq;
  ReflexGoal blue;
  ReflexGoal yellow;
} ReflexGoals;
REFLEX_STATIC_ASSERT(sizeof(ReflexGoals) == 88, "ReflexGoals layout");

typedef struct ReflexPosts {
  uint64_t frame_seq;
  ReflexGoal blue;
  ReflexGoal yellow;
} ReflexPosts;
REFLEX_STATIC_ASSERT(sizeof(ReflexPosts) == 88, "ReflexPosts layout");

/* Line point classification. */
#define REFLEX_LINE_UNKNOWN 0
#define REFLEX_LINE_FIELD 1     /* white field marking */
#define REFLEX_LINE_BORDER 2    /* field border */
#define REFLEX_LINE_CIRCLE 3    /* centre circle */
#define REFLEX_LINE_GOAL_AREA 4

typedef struct ReflexLinePoint {
  float x;              /* m */
  float y;
  uint8_t classification; /* REFLEX_LINE_* */
  uint8_t reserved[3];
} ReflexLinePoint;
REFLEX_STATIC_ASSERT(sizeof(ReflexLinePoint) == 12, "ReflexLinePoint layout");

/* FIELD_LINES: up to REFLEX_MAX_LINE_POINTS line points (tracker Line). */
typedef struct ReflexFieldLines {
  uint64_t frame_seq;
  int32_t camera;
  uint32_t count;       /* valid entries of points[] */
  ReflexLinePoint points[REFLEX_MAX_LINE_POINTS];
} ReflexFieldLines;
REFLEX_STATIC_ASSERT(sizeof(ReflexFieldLines) == 16 + 12 * REFLEX_MAX_LINE_POINTS, "ReflexFieldLines layout");

/* No obstacle in a sector. */
#define REFLEX_OBSTACLE_NONE (-1.0f)

/* OBSTACLES: nearest obstacle per angular sector (hard tasks Avoid_Fr, Avoid_Om). Sector i covers
 * [first_sector_rad + i * sector_width_rad, first_sector_rad + (i + 1) * sector_width_rad). */
typedef struct ReflexObstacles {
  uint64_t frame_seq;
  int32_t camera;
  uint32_t sector_count;  /* valid entries of nearest_m[], <= REFLEX_OBSTACLE_SECTORS */
  float first_sector_rad;
  float sector_width_rad;
  float nearest_m[REFLEX_OBSTACLE_SECTORS]; /* m, or REFLEX_OBSTACLE_NONE */
} ReflexObstacles;
REFLEX_STATIC_ASSERT(sizeof(ReflexObstacles) == 24 + 4 * REFLEX_OBSTACLE_SECTORS, "ReflexObstacles layout");

/* Task states (ReflexTaskHealth.state). */
#define REFLEX_TASKSTATE_STARTING 0   /* not ready yet */
#define REFLEX_TASKSTATE_RUNNING 1    /* activations flowing */
#define REFLEX_TASKSTATE_RESTARTING 2 /* crashed; restarting after its back-off */
#define REFLEX_TASKSTATE_DEAD 3       /* given up on (crashing faster than policy.max_restarts per window) */
#define REFLEX_TASKSTATE_STALLED 4    /* frames arrive but it does not run (hung, stopped) */

/* Timing health of one vision task (hard task or soft tracker). */
typedef struct ReflexTaskHealth {
  char name[REFLEX_TASK_NAME_LEN];  /* NUL-terminated, e.g. "Ball_Fr" */
  uint32_t activations;
  uint32_t overruns;
  uint32_t skipped_frames;
  uint32_t deadline_misses;
  uint32_t max_interval_us;       /* longest time between two activations */
  uint32_t last_response_us;      /* release to end of the last activation */
  uint32_t worst_response_us;     /* longest release to end so far */
  uint32_t watchdog;              /* releases with no frame in time (hard tasks) */
  uint8_t hard;                   /* 1: a hard task */
  uint8_t state;                  /* REFLEX_TASKSTATE_* */
  uint16_t restarts;              /* crashes it was restarted after */
  uint32_t reserved;
} ReflexTaskHealth;
REFLEX_STATIC_ASSERT(sizeof(ReflexTaskHealth) == 56, "ReflexTaskHealth layout");

/* Camera states (ReflexCameraHealth.state). */
#define REFLEX_CAMSTATE_OFF 0        /* no capture process runs it (not started, failed, exited) */
#define REFLEX_CAMSTATE_STREAMING 1  /* frames flowing */
#define REFLEX_CAMSTATE_LOST 2       /* unplugged / failed mid-stream: reopening with back-off */
#define REFLEX_CAMSTATE_ENDED 3      /* the source ended (recording, video) or the frame budget */

/* Health of one camera (its capture process). */
typedef struct ReflexCameraHealth {
  char name[REFLEX_TASK_NAME_LEN];  /* NUL-terminated, e.g. "front" */
  uint32_t state;                   /* REFLEX_CAMSTATE_* */
  uint32_t reserved;
  uint64_t frames;                  /* frames published */
  uint64_t dropped;                 /* frames lost by the source (V4L2 sequence gaps) */
  uint64_t lost;                    /* times the camera was lost mid-stream (unplugged) */
  uint64_t source_errors;           /* frames the source failed to deliver */
} ReflexCameraHealth;
REFLEX_STATIC_ASSERT(sizeof(ReflexCameraHealth) == 56, "ReflexCameraHealth layout");

/* Degraded states of the vision subsystem (ReflexVisionHealth.degraded): each bit set means
 * something is wrong now and was said on the supervisor's stderr. */
#define REFLEX_DEGRADED_HARD_MISS (1u << 0)     /* a hard task missed a deadline */
#define REFLEX_DEGRADED_EXEC_STALLED (1u << 1)  /* the RT executive stopped running (hung, stopped) */
#define REFLEX_DEGRADED_TRACKER_DEAD (1u << 2)  /* a soft tracker was given up on */
#define REFLEX_DEGRADED_RTDB_WRITES (1u << 3)   /* RTDB writes of a task fail */
#define REFLEX_DEGRADED_CAMERA (1u << 4)        /* a camera is lost or off */
#define REFLEX_DEGRADED_TRACE (1u << 5)         /* activation records were dropped */

/* VISION_HEALTH: one entry per vision task, then one per camera (appended after tasks[]). */
typedef struct ReflexVisionHealth {
  uint64_t frame_seq;             /* newest frame any task used */
  uint32_t task_count;            /* valid entries of tasks[] */
  uint32_t camera_count;          /* valid entries of cameras[] */
  uint32_t degraded;              /* REFLEX_DEGRADED_* bits */
  uint32_t hard_misses;           /* hard-task deadline misses so far */
  uint32_t exec_stalls;           /* times the RT executive was found stalled */
  uint32_t reserved;
  ReflexTaskHealth tasks[REFLEX_MAX_VISION_TASKS];
  ReflexCameraHealth cameras[REFLEX_MAX_VISION_CAMERAS];
} ReflexVisionHealth;
REFLEX_STATIC_ASSERT(sizeof(ReflexVisionHealth) == 32 + 56 * REFLEX_MAX_VISION_TASKS + 56 * REFLEX_MAX_VISION_CAMERAS,
                     "ReflexVisionHealth layout");

/* --- Team world state (written by the team side, linux_side/team; shown by the base station) ---
 * Field frame: origin at the centre spot, x towards the yellow goal, y to its left, metres;
 * headings radians counter-clockwise from +x. */

/* Pose sources (ReflexPose.source). */
#define REFLEX_POSE_NONE 0          /* not localised: the other fields are meaningless */
#define REFLEX_POSE_LOCALISATION 1  /* the robot's own localisation */
#define REFLEX_POSE_SIM_TRUTH 2     /* the synthetic field's truth (no localisation running) */

/* POSE: where the robot believes it is. */
typedef struct ReflexPose {
  uint64_t frame_seq;   /* frame the estimate belongs to */
  float x;              /* m, field frame */
  float y;
  float heading_rad;
  float confidence;     /* 0..1 */
  int32_t source;       /* REFLEX_POSE_* */
  uint32_t reserved;
} ReflexPose;
REFLEX_STATIC_ASSERT(sizeof(ReflexPose) == 32, "ReflexPose layout");

/* WORLD_BALL: the ball in field coordinates, from the robot's freshest sighting (BALL_FR or
 * BALL_OM, robot frame) and its POSE. */
typedef struct ReflexWorldBall {
  uint64_t frame_seq;   /* frame of the sighting used */
  int32_t found;        /* 1: x, y valid; 0: no camera has seen it within the limit */
  int32_t camera;       /* REFLEX_CAMERA_* of the sighting */
  float x;              /* m, field frame */
  float y;
  float confidence;     /* the tracker's, 0..1 */
  uint32_t age_ms;      /* age of the sighting when this item was written */
} ReflexWorldBall;
REFLEX_STATIC_ASSERT(sizeof(ReflexWorldBall) == 32, "ReflexWorldBall layout");

#define REFLEX_MAX_WORLD_OBSTACLES 16

/* One obstacle in field coordinates (clustered from adjacent OBSTACLES sectors). */
typedef struct ReflexWorldObstacle {
  float x;              /* m, field frame: nearest point seen */
  float y;
  float width_m;        /* apparent width (arc of its sectors at its distance) */
  int32_t camera;       /* REFLEX_CAMERA_* */
} ReflexWorldObstacle;
REFLEX_STATIC_ASSERT(sizeof(ReflexWorldObstacle) == 16, "ReflexWorldObstacle layout");

/* WORLD_OBSTACLES: the robot's obstacles in field coordinates, nearest first. */
typedef struct ReflexWorldObstacles {
  uint64_t frame_seq;
  uint32_t count;       /* valid entries of obstacles[] */
  uint32_t age_ms;      /* age of the older of the two OBSTACLES items used */
  ReflexWorldObstacle obstacles[REFLEX_MAX_WORLD_OBSTACLES];
} ReflexWorldObstacles;
REFLEX_STATIC_ASSERT(sizeof(ReflexWorldObstacles) == 16 + 16 * REFLEX_MAX_WORLD_OBSTACLES, "ReflexWorldObstacles layout");

#define REFLEX_MAX_TRUTH_ROBOTS 8

/* SIM_TRUTH: what the synthetic field knows (written only when the cameras are synthetic): the
 * robot's true pose, the true ball and the other robots, so a base station can show estimate and
 * truth side by side. */
typedef struct ReflexSimTruth {
  uint64_t frame_seq;
  float robot_x;        /* m, field frame */
  float robot_y;
  float robot_heading_rad;
  float ball_x;
  float ball_y;
  uint32_t robot_count; /* valid entries of robots_xy[] */
  float robots_xy[REFLEX_MAX_TRUTH_ROBOTS][2];
} ReflexSimTruth;
REFLEX_STATIC_ASSERT(sizeof(ReflexSimTruth) == 32 + 8 * REFLEX_MAX_TRUTH_ROBOTS, "ReflexSimTruth layout");

#ifdef __cplusplus
}
#endif

#endif /* REFLEX_ITEMS_H */
