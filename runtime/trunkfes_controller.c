/* trunkfes_controller.c: see trunkfes_controller.h. Every comparison that could meet a NaN is an
 * equality (a quiet comparison), made before any ordered one, so no input raises FE_INVALID. */
#include "trunkfes_controller.h"

#include <math.h>

/* Angles beyond this (deg) are refused: far past any posture, and small enough that squared
 * distances cannot overflow. */
#define ANGLE_LIMIT_DEG 1e6
/* A coordinate this close to a node (in steps) is on it: the node's value, exactly. */
#define NODE_SNAP 1e-9

static int is_usable_angle(double x) {
  if (x != x) return 0; /* NaN, by a quiet comparison */
  return x <= ANGLE_LIMIT_DEG && x >= -ANGLE_LIMIT_DEG;
}

static void set_all(double* values, int n, double v) {
  int k;
  for (k = 0; k < n; ++k) values[k] = v;
}

/* Where x lies on an axis of `count` nodes: the node below (*index) and the fraction to the next
 * (*fraction in [0, 1)); 0 when x is off the axis. */
static int axis_position(double x, double from, double step, int count, int* index, double* fraction) {
  double u = (x - from) / step;
  int i;
  if (u < -NODE_SNAP || u > (double)(count - 1) + NODE_SNAP) return 0;
  if (u < 0.0) u = 0.0;
  if (u > (double)(count - 1)) u = (double)(count - 1);
  i = (int)u;
  u -= (double)i;
  if (u < NODE_SNAP) u = 0.0;
  if (u > 1.0 - NODE_SNAP) {
    ++i;
    u = 0.0;
  }
  *index = i;
  *fraction = u;
  return 1;
}

/* Bilinear interpolation when every corner with a non-zero weight is in the region. */
static int interpolate(const trunkfes_controller_table* t, double pitch, double roll, double* out) {
  int i, j, c, k, n = t->channel_count;
  double s, r, w[4];
  int node[4];
  if (!axis_position(pitch, t->pitch_from_deg, t->pitch_step_deg, t->pitch_count, &i, &s)) return 0;
  if (!axis_position(roll, t->roll_from_deg, t->roll_step_deg, t->roll_count, &j, &r)) return 0;
  w[0] = (1.0 - s) * (1.0 - r);
  w[1] = (1.0 - s) * r;
  w[2] = s * (1.0 - r);
  w[3] = s * r;
  node[0] = i * t->roll_count + j;
  node[1] = node[0] + 1;
  node[2] = node[0] + t->roll_count;
  node[3] = node[2] + 1;
  for (c = 0; c < 4; ++c)
    if (w[c] != 0.0 && !t->region[node[c]]) return 0;
  set_all(out, n, 0.0);
  for (c = 0; c < 4; ++c) {
    const double* v = t->excitation + (long)node[c] * n;
    if (w[c] == 0.0) continue;
    if (w[c] == 1.0) {
      for (k = 0; k < n; ++k) out[k] = v[k];
      return 1;
    }
    for (k = 0; k < n; ++k) out[k] += w[c] * v[k];
  }
  return 1;
}

/* The region node nearest (pitch, roll), or -1 when the region is empty. */
static long nearest_region_node(const trunkfes_controller_table* t, double pitch, double roll) {
  long best = -1, node = 0;
  double best_d2 = 0.0;
  int i, j;
  for (i = 0; i < t->pitch_count; ++i) {
    double dp = pitch - (t->pitch_from_deg + i * t->pitch_step_deg);
    for (j = 0; j < t->roll_count; ++j, ++node) {
      double dr = roll - (t->roll_from_deg + j * t->roll_step_deg), d2 = dp * dp + dr * dr;
      if (!t->region[node]) continue;
      if (best < 0 || d2 < best_d2) {
        best = node;
        best_d2 = d2;
      }
    }
  }
  return best;
}

int trunkfes_controller_excitation(const trunkfes_controller_table* t, double pitch_deg, double roll_deg, double* excitation,
                                   trunkfes_controller_lookup* lookup) {
  trunkfes_controller_lookup found = {TRUNKFES_CONTROLLER_INVALID, 0.0, 0.0};
  int mirrored = 0, k, n = t->channel_count;
  double roll = roll_deg;
  if (t->format != TRUNKFES_CONTROLLER_FORMAT || !is_usable_angle(pitch_deg) || !is_usable_angle(roll_deg)) {
    set_all(excitation, n, 0.0);
    if (lookup) *lookup = found;
    return found.status;
  }
  if (t->mirror_roll && roll < 0.0) {
    roll = -roll;
    mirrored = 1;
  }
  if (interpolate(t, pitch_deg, roll, excitation)) {
    found.status = TRUNKFES_CONTROLLER_INSIDE;
    found.pitch_deg = pitch_deg;
    found.roll_deg = roll_deg;
  } else {
    long node = nearest_region_node(t, pitch_deg, roll);
    if (node < 0) {
      set_all(excitation, n, 0.0);
      if (lookup) *lookup = found;
      return found.status;
    }
    for (k = 0; k < n; ++k) excitation[k] = t->excitation[node * n + k];
    found.status = TRUNKFES_CONTROLLER_OUTSIDE;
    {
      const long pitch_index = node / t->roll_count, roll_index = node % t->roll_count;
      found.pitch_deg = t->pitch_from_deg + (double)pitch_index * t->pitch_step_deg;
      found.roll_deg = t->roll_from_deg + (double)roll_index * t->roll_step_deg;
    }
    if (mirrored) found.roll_deg = -found.roll_deg;
  }
  if (mirrored) {
    /* The values at +roll are the other side's: channel k takes its mirror's value. At most the
     * table's channels, swapped in pairs (channel_mirror is an involution). */
    for (k = 0; k < n; ++k) {
      int m = t->channel_mirror[k];
      if (m > k) {
        double v = excitation[k];
        excitation[k] = excitation[m];
        excitation[m] = v;
      }
    }
  }
  if (lookup) *lookup = found;
  return found.status;
}

/* pi, as a literal: C99's <math.h> does not define M_PI. */
#define PI_VALUE 3.14159265358979323846

double trunkfes_recruitment_activation(const trunkfes_recruitment_curve* c, double w) {
  double x;
  if (w != w) return 0.0;
  if (w <= c->threshold_us) return 0.0;
  if (!(c->saturation_us > c->threshold_us) || w >= c->saturation_us) return 1.0;
  x = (w - c->threshold_us) / (c->saturation_us - c->threshold_us);
  if (c->shape == TRUNKFES_RECRUITMENT_SMOOTH) return 0.5 * (1.0 - cos(PI_VALUE * x));
  return x;
}

double trunkfes_recruitment_pulse_width(const trunkfes_recruitment_curve* c, double a) {
  double span = c->saturation_us - c->threshold_us;
  if (a != a || a <= 0.0) return 0.0;
  if (a >= 1.0 || !(span > 0.0)) return c->saturation_us;
  if (c->shape == TRUNKFES_RECRUITMENT_SMOOTH) return c->threshold_us + span * acos(1.0 - 2.0 * a) / PI_VALUE;
  return c->threshold_us + span * a;
}

void trunkfes_controller_pulse_widths(const trunkfes_controller_table* t, const double* excitation, double* pulse_width_us) {
  int k;
  for (k = 0; k < t->channel_count; ++k) pulse_width_us[k] = trunkfes_recruitment_pulse_width(&t->recruitment[k], excitation[k]);
}
