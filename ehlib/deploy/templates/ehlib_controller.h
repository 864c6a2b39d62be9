${about}#ifndef EHLIB_CONTROLLER_H
#define EHLIB_CONTROLLER_H

#include <stddef.h>

#define EHLIB_PERIOD ${period}
${sample_time}
size_t ehlib_state_size(void);
void ehlib_init(void *state);
double ehlib_step(void *state, double measured_output);

#endif
