/* trunkfes_controller.h: the embeddable runtime of an exported posture-controller table
 * (`trunkfes export-controller`), for a stimulator's firmware.
 *
 * C99, no dependency beyond the C standard library (<math.h> for the smooth recruitment curve),
 * no allocation, no global state, and no invalid-operation, division-by-zero or overflow
 * floating-point exception for any input (NaN and infinite angles included). The table is the
 * generated header's `static const trunkfes_controller_table`; the runtime only reads it.
 *
 * Angles are degrees, as the study grid's: trunk pitch (flexion positive) and trunk roll (right
 * lateral bend positive), measured from the nominal upright posture. Excitations are in [0, 1];
 * pulse widths in microseconds. */
#ifndef TRUNKFES_CONTROLLER_H
#define TRUNKFES_CONTROLLER_H

#ifdef __cplusplus
extern "C" {
#endif

/* The table layout this runtime reads (the exported header says which it was written for). */
#define TRUNKFES_CONTROLLER_FORMAT 1

/* Activation against pulse width of one channel (a recruitment curve): zero up to the threshold,
 * full at saturation and beyond, between them linear (TRUNKFES_RECRUITMENT_LINEAR) or the smooth
 * half-cosine S, flat at both ends as measured isometric recruitment curves are
 * (TRUNKFES_RECRUITMENT_SMOOTH): a = (1 - cos(pi (w - threshold) / (saturation - threshold))) / 2. */
#define TRUNKFES_RECRUITMENT_LINEAR 0
#define TRUNKFES_RECRUITMENT_SMOOTH 1
typedef struct {
  int shape;            /* TRUNKFES_RECRUITMENT_LINEAR or _SMOOTH */
  double threshold_us;  /* >= 0: the widest pulse that recruits nothing */
  double saturation_us; /* > threshold_us: the narrowest pulse that recruits the whole muscle */
} trunkfes_recruitment_curve;

/* An exported table: one case's channel excitations over the posture grid. Node (i, j) is trunk
 * pitch pitch_from_deg + i pitch_step_deg and roll roll_from_deg + j roll_step_deg; arrays are
 * node-major, node index i * roll_count + j. */
typedef struct {
  int format;                       /* TRUNKFES_CONTROLLER_FORMAT */
  int channel_count;                /* the length of every per-channel array and of the output */
  const char* const* channel_names; /* channel_count names ("ES_r", "EO+IO_l", ...) */
  int pitch_count, roll_count;      /* >= 1 nodes along each axis */
  double pitch_from_deg, pitch_step_deg;
  double roll_from_deg, roll_step_deg; /* steps > 0 */
  /* Per node: 1 where the node belongs to the controller's region (the feasible postures
   * connected to the nominal one), else 0. */
  const unsigned char* region;
  const double* excitation;                      /* node-major, channel_count per node; 0 outside the region */
  const trunkfes_recruitment_curve* recruitment; /* channel_count curves */
  /* 1: the grid holds roll >= 0 only and the model is mirror symmetric: a posture at roll -r takes
   * the values at +r with each channel and its other side's swapped (channel_mirror). */
  int mirror_roll;
  const int* channel_mirror; /* channel_count: the other side's channel */
} trunkfes_controller_table;

/* What trunkfes_controller_excitation found. */
#define TRUNKFES_CONTROLLER_INSIDE 0  /* interpolated inside the region */
#define TRUNKFES_CONTROLLER_OUTSIDE 1 /* outside it: the nearest region node's values */
#define TRUNKFES_CONTROLLER_INVALID                         \
  2 /* not finite or beyond +-1e6 deg, an empty region or a \
       table of another format: every excitation 0 */
typedef struct {
  int status;                 /* one of the three above */
  double pitch_deg, roll_deg; /* the posture the excitations belong to: the asked one when
                                 inside, the nearest region node when outside, 0 when invalid */
} trunkfes_controller_lookup;

/* Each channel's excitation (channel_count values into `excitation`) at trunk pitch and roll
 * (deg): bilinear interpolation between the four surrounding nodes when every node with a
 * non-zero weight is in the region (so at a node, exactly the node's value), otherwise the values
 * of the region node nearest in (pitch, roll) degrees, the first in node order on a tie. `lookup`
 * may be NULL. Returns the status. */
int trunkfes_controller_excitation(const trunkfes_controller_table* table, double pitch_deg, double roll_deg, double* excitation,
                                   trunkfes_controller_lookup* lookup);

/* A channel's activation at a pulse width (us): 0 below threshold, 1 at saturation and above; NaN
 * gives 0. */
double trunkfes_recruitment_activation(const trunkfes_recruitment_curve* curve, double pulse_width_us);

/* Its inverse: the pulse width (us) that recruits `activation`: 0 (no pulse) for activation <= 0
 * or NaN, saturation for activation >= 1, strictly increasing in between (from the threshold). */
double trunkfes_recruitment_pulse_width(const trunkfes_recruitment_curve* curve, double activation);

/* Every channel's pulse width (us) for the excitations of trunkfes_controller_excitation. */
void trunkfes_controller_pulse_widths(const trunkfes_controller_table* table, const double* excitation, double* pulse_width_us);

#ifdef __cplusplus
}
#endif

#endif /* TRUNKFES_CONTROLLER_H */
