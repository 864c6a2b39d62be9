${about}#ifndef EHLIB_CONTROLLER_H
#define EHLIB_CONTROLLER_H

#include <stddef.h>

#define EHLIB_PERIOD ${period}
${sample_time}
/* ehlib_status flags */
#define EHLIB_STATUS_WATCHDOG 1            /* tripped: the nominal input alone (latched) */
#define EHLIB_STATUS_SPEED_OUT_OF_RANGE 2  /* the speed is outside the family's, or not set */
#define EHLIB_STATUS_POINT_IRREGULAR 4     /* a point skipped, repeated or out of order */
#define EHLIB_STATUS_CLAMPED 8             /* a command clamped to the bounds */
#define EHLIB_STATUS_SENSOR 16             /* a measurement not finite (held over) */

size_t ehlib_state_size(void);
void ehlib_init(void *state);
double ehlib_step(void *state, double measured_output);
double ehlib_step_at(void *state, size_t point, double measured_output);
void ehlib_set_speed(void *state, double revolutions_per_s);
int ehlib_status(const void *state);

#endif
