/* Built by cmake/test_controller_c99.cmake against an exported case-8 table, as firmware would
 * build it (-std=c99 -Wall -Wextra -Wpedantic -Werror): every node through the runtime gives the
 * header's own values, inside exactly on the region, the pulse widths the header lists, and a
 * posture off the grid is flagged. Prints what it checked; exit status 1 on any mismatch. */
#define TRUNKFES_CASE_08_DEFINE
#include "controller_case_08.h"

#include <stdio.h>

int main(void) {
  const trunkfes_controller_table* t = &trunkfes_case_08;
  double u[TRUNKFES_CASE_08_CHANNELS], w[TRUNKFES_CASE_08_CHANNELS];
  trunkfes_controller_lookup where;
  int i, j, k, bad = 0, inside = 0;
  for (i = 0; i < t->pitch_count; ++i)
    for (j = 0; j < t->roll_count; ++j) {
      const int node = i * t->roll_count + j;
      const double pitch = t->pitch_from_deg + i * t->pitch_step_deg, roll = t->roll_from_deg + j * t->roll_step_deg;
      const int status = trunkfes_controller_excitation(t, pitch, roll, u, &where);
      if ((status == TRUNKFES_CONTROLLER_INSIDE) != (t->region[node] == 1)) ++bad;
      if (status != TRUNKFES_CONTROLLER_INSIDE) continue;
      ++inside;
      trunkfes_controller_pulse_widths(t, u, w);
      for (k = 0; k < t->channel_count; ++k) {
        if (u[k] != t->excitation[node * t->channel_count + k]) ++bad;
        if (w[k] != trunkfes_case_08_pulse_width_us[node * t->channel_count + k]) ++bad;
      }
    }
  if (trunkfes_controller_excitation(t, t->pitch_from_deg - 30.0, 0.0, u, &where) != TRUNKFES_CONTROLLER_OUTSIDE) ++bad;
  printf("case 8 table: %d channels, %d of %d nodes inside the region, %d mismatches\n", t->channel_count, inside,
         t->pitch_count * t->roll_count, bad);
  return bad != 0 || inside == 0;
}
