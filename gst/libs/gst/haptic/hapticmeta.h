/* gst-haptic metadata: what the haptic elements attach to video buffers.
 *
 * Three metas, one per stage of the thesis's chain, each a single allocation
 * per buffer, registered with the tags "video" and "size" and a transform that
 * rescales pixel quantities when a buffer passes videoscale:
 *
 *   GstHapticTracksMeta  feature tracks (featuretrack): per feature its id,
 *                        previous and current position (px), status and age;
 *                        the region used and Δt between the two frames (ns).
 *   GstHapticMotionMeta  motion (flowvelocity, posit-pose): linear velocity
 *                        (px/s for image motion, m/s for pose), angular
 *                        velocity (rad/s), which degrees of freedom are valid,
 *                        the number of samples behind it, the region.
 *   GstHapticPoseMeta    object pose in the camera frame (posit-pose, 6DOF).
 *   GstHapticForceMeta   force (N) and torque (N·m) in the device frame
 *                        (gaincontrol), which components are valid, the law.
 *
 * Only what a stage computes is attached and marked valid: a 2DOF chain
 * carries no torque. Image frame: x right, y down, px, origin top-left.
 * Device frame: x right, y up, z toward the user, SI units.
 *
 * The one thing that flows upstream is the pointer: a custom upstream event
 * "haptic-pointer" from the device sink (gst_haptic_pointer_event_new()).
 *
 * Apps read the metas with gst_buffer_get_haptic_*_meta() from a pad probe
 * or an appsink; link with `pkg-config --libs gst-haptic-meta-1.0`.
 */
#ifndef GST_HAPTIC_META_H
#define GST_HAPTIC_META_H

#include <gst/gst.h>

G_BEGIN_DECLS

/* A rectangle in image px (floats: it scales through videoscale). */
typedef struct {
  gfloat x, y, width, height;
} GstHapticRect;

/* Degrees of freedom, as bits of a validity mask. */
typedef enum {
  GST_HAPTIC_DOF_NONE = 0,
  GST_HAPTIC_DOF_X = 1 << 0, /* linear x (motion) or force x */
  GST_HAPTIC_DOF_Y = 1 << 1,
  GST_HAPTIC_DOF_Z = 1 << 2,
  GST_HAPTIC_DOF_RX = 1 << 3, /* angular x (motion) or torque x */
  GST_HAPTIC_DOF_RY = 1 << 4,
  GST_HAPTIC_DOF_RZ = 1 << 5,
} GstHapticDof;
#define GST_HAPTIC_DOF_LINEAR (GST_HAPTIC_DOF_X | GST_HAPTIC_DOF_Y | GST_HAPTIC_DOF_Z)
#define GST_HAPTIC_DOF_ANGULAR (GST_HAPTIC_DOF_RX | GST_HAPTIC_DOF_RY | GST_HAPTIC_DOF_RZ)
GType gst_haptic_dof_get_type(void);
#define GST_TYPE_HAPTIC_DOF (gst_haptic_dof_get_type())

/* --- feature tracks --------------------------------------------------- */

typedef enum {
  GST_HAPTIC_TRACK_NEW = 0,     /* detected in this frame, no previous position */
  GST_HAPTIC_TRACK_TRACKED = 1, /* followed from the previous frame */
  GST_HAPTIC_TRACK_LOST = 2,    /* could not be followed into this frame */
} GstHapticTrackStatus;

typedef struct {
  guint32 id;            /* stable for the life of the feature */
  guint32 age;           /* frames it has been followed */
  gfloat prev_x, prev_y; /* px, previous frame */
  gfloat x, y;           /* px, this frame */
  guint8 status;         /* GstHapticTrackStatus */
  guint8 reserved[3];
} GstHapticTrack;

/* Bits of GstHapticTracksMeta.flags. */
typedef enum {
  GST_HAPTIC_TRACKS_FLAG_NONE = 0,
  /* A shot cut between the previous frame and this one: every track of the
   * old shot is LOST, the NEW ones are detected in the new shot, and no
   * track is TRACKED across it (no motion to feel on this frame). */
  GST_HAPTIC_TRACKS_FLAG_CUT = 1 << 0,
} GstHapticTracksFlags;

typedef struct {
  GstMeta meta;
  GstHapticRect roi; /* px, the region features were taken from */
  GstClockTime dt;   /* ns between the previous frame and this one, or GST_CLOCK_TIME_NONE */
  guint n_tracks;
  GstHapticTrack *tracks; /* n_tracks entries, owned by the meta */
  guint flags;            /* GstHapticTracksFlags */
} GstHapticTracksMeta;

GType gst_haptic_tracks_meta_api_get_type(void);
#define GST_HAPTIC_TRACKS_META_API_TYPE (gst_haptic_tracks_meta_api_get_type())
const GstMetaInfo *gst_haptic_tracks_meta_get_info(void);
#define GST_HAPTIC_TRACKS_META_INFO (gst_haptic_tracks_meta_get_info())
/* Adds a tracks meta with room for n_tracks zeroed entries. */
GstHapticTracksMeta *gst_buffer_add_haptic_tracks_meta(GstBuffer *buffer, guint n_tracks);
#define gst_buffer_get_haptic_tracks_meta(b) \
  ((GstHapticTracksMeta *)gst_buffer_get_meta((b), GST_HAPTIC_TRACKS_META_API_TYPE))

/* --- motion ------------------------------------------------------------ */

typedef enum {
  GST_HAPTIC_UNITS_PIXELS = 0, /* linear in px/s, image frame (x right, y down) */
  GST_HAPTIC_UNITS_METRES = 1, /* linear in m/s, camera frame */
} GstHapticUnits;
GType gst_haptic_units_get_type(void);
#define GST_TYPE_HAPTIC_UNITS (gst_haptic_units_get_type())

typedef struct {
  GstMeta meta;
  gdouble linear[3];  /* px/s or m/s, see units */
  gdouble angular[3]; /* rad/s */
  guint valid;        /* GstHapticDof bits */
  GstHapticUnits units;
  guint n_samples;   /* features (or points) behind the estimate */
  GstHapticRect roi; /* px */
  GstClockTime dt;   /* ns over which it was measured, or GST_CLOCK_TIME_NONE */
  /* How much of the estimate to trust, 0..1 (1 unless the producer says
   * less: few inliers, a wide spread, a shot cut). gaincontrol scales the
   * felt force by it; 0 with valid bits set means "measured, but nothing
   * to feel". */
  gdouble confidence;
} GstHapticMotionMeta;

GType gst_haptic_motion_meta_api_get_type(void);
#define GST_HAPTIC_MOTION_META_API_TYPE (gst_haptic_motion_meta_api_get_type())
const GstMetaInfo *gst_haptic_motion_meta_get_info(void);
#define GST_HAPTIC_MOTION_META_INFO (gst_haptic_motion_meta_get_info())
GstHapticMotionMeta *gst_buffer_add_haptic_motion_meta(GstBuffer *buffer);
#define gst_buffer_get_haptic_motion_meta(b) \
  ((GstHapticMotionMeta *)gst_buffer_get_meta((b), GST_HAPTIC_MOTION_META_API_TYPE))

/* --- pose (6DOF) ------------------------------------------------------------ */

/* Object pose in the camera frame (x right, y down, z forward, metres):
 * X_camera = R·X_model + T (thesis eq. (13)-(15)). */
typedef struct {
  GstMeta meta;
  gdouble rotation[9];    /* R, row-major (r00 r01 r02 r10 ...), eq. (14) */
  gdouble translation[3]; /* T in m, eq. (15) */
  gdouble euler[3];       /* θx, θy, θz in rad, R = Rz(θz)·Ry(θy)·Rx(θx), eq. (16)-(31) */
  guint n_points;         /* 2D-3D correspondences used */
  gdouble reprojection_error_px; /* RMS, px */
  gboolean valid;
} GstHapticPoseMeta;

GType gst_haptic_pose_meta_api_get_type(void);
#define GST_HAPTIC_POSE_META_API_TYPE (gst_haptic_pose_meta_api_get_type())
const GstMetaInfo *gst_haptic_pose_meta_get_info(void);
#define GST_HAPTIC_POSE_META_INFO (gst_haptic_pose_meta_get_info())
GstHapticPoseMeta *gst_buffer_add_haptic_pose_meta(GstBuffer *buffer);
#define gst_buffer_get_haptic_pose_meta(b) \
  ((GstHapticPoseMeta *)gst_buffer_get_meta((b), GST_HAPTIC_POSE_META_API_TYPE))

/* --- force ------------------------------------------------------------- */

typedef enum {
  GST_HAPTIC_LAW_LINEAR = 0, /* thesis eq. (3)-(5), (36)-(41) */
  GST_HAPTIC_LAW_ARCTAN = 1, /* thesis eq. (7), (12), (44), (45) */
} GstHapticLaw;
GType gst_haptic_law_get_type(void);
#define GST_TYPE_HAPTIC_LAW (gst_haptic_law_get_type())

typedef struct {
  GstMeta meta;
  gdouble force[3];  /* N, device frame: x right, y up, z toward the user */
  gdouble torque[3]; /* N·m, device frame */
  guint valid;       /* GstHapticDof bits: X..Z force, RX..RZ torque */
  GstHapticLaw law;
} GstHapticForceMeta;

GType gst_haptic_force_meta_api_get_type(void);
#define GST_HAPTIC_FORCE_META_API_TYPE (gst_haptic_force_meta_api_get_type())
const GstMetaInfo *gst_haptic_force_meta_get_info(void);
#define GST_HAPTIC_FORCE_META_INFO (gst_haptic_force_meta_get_info())
GstHapticForceMeta *gst_buffer_add_haptic_force_meta(GstBuffer *buffer);
#define gst_buffer_get_haptic_force_meta(b) \
  ((GstHapticForceMeta *)gst_buffer_get_meta((b), GST_HAPTIC_FORCE_META_API_TYPE))

/* --- the pointer, upstream ------------------------------------------------ */

#define GST_HAPTIC_POINTER_EVENT_NAME "haptic-pointer"

/* Grip pose in the device frame: position in m, orientation as a unit
 * quaternion (w, x, y, z); workspace: the device's full width, height and
 * depth in m (so receivers can map position to the image, eq. (8a)/(8b)). */
typedef struct {
  gdouble position[3];
  gdouble orientation[4];
  gdouble workspace[3];
  GstClockTime timestamp; /* running time the pose was read at, or NONE */
} GstHapticPointer;

GstEvent *gst_haptic_pointer_event_new(const GstHapticPointer *pointer);
/* TRUE if event is a haptic-pointer event with every field present and finite. */
gboolean gst_haptic_pointer_event_parse(GstEvent *event, GstHapticPointer *pointer);

G_END_DECLS

#endif /* GST_HAPTIC_META_H */
