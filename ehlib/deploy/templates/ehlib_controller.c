${about}#include <stdint.h>
#include "ehlib_controller.h"
#define N ${period}
#define L ${preview}
#define WIDTH ${width}
#define H ${reach}
#define RING ${ring}
${tables}
typedef struct {
    unsigned long long k;     /* samples since ehlib_init */
    double e[WIDTH];          /* the last errors: e(k) at k mod WIDTH */
    double u_rep[RING];       /* the repetitive correction: u_rep(k) at k mod RING */
    double w[RING];           /* the corrections w(k) at k mod RING */
} ehlib_state;

size_t ehlib_state_size(void) { return sizeof(ehlib_state); }

void ehlib_init(void *state)
{
    ehlib_state *s = (ehlib_state *)state;
    unsigned int i;
    s->k = 0;
    for (i = 0; i < WIDTH; i++) s->e[i] = 0.0;
    for (i = 0; i < RING; i++) { s->u_rep[i] = 0.0; s->w[i] = 0.0; }
}

double ehlib_step(void *state, double measured_output)
{
    ehlib_state *s = (ehlib_state *)state;
    unsigned long long k = s->k;
    unsigned int j = (unsigned int)(k % N);
${step}}
