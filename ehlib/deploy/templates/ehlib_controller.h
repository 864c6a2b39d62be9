${about}#ifndef EHLIB_CONTROLLER_H
#define EHLIB_CONTROLLER_H

#include <stddef.h>

#define EHLIB_PERIOD ${period}
${sample_time}
/* ehlib_status flags */
#define EHLIB_STATUS_WATCHDOG 1            /* tripped: the fallback alone (until ehlib_rearm) */
#define EHLIB_STATUS_SPEED_OUT_OF_RANGE 2  /* the speed is outside the family's, or not set */
#define EHLIB_STATUS_POINT_IRREGULAR 4     /* points irregular since ehlib_irregular_points */
#define EHLIB_STATUS_CLAMPED 8             /* a command clamped to the bounds */
#define EHLIB_STATUS_SENSOR 16             /* a measurement not finite (held over) */
#define EHLIB_STATUS_INPUT_LIMITED 32      /* the plant got another input (ehlib_applied) */
#define EHLIB_STATUS_REARM_SAFE 64         /* tripped, the last period healthy: rearm is safe */

size_t ehlib_state_size(void);
void ehlib_init(void *state);
double ehlib_step(void *state, double measured_output);
double ehlib_step_at(void *state, size_t point, double measured_output);
void ehlib_set_speed(void *state, double revolutions_per_s);
int ehlib_status(const void *state);
void ehlib_applied(void *state, double value);
int ehlib_rearm(void *state);
unsigned long ehlib_irregular_points(void *state);

#endif
