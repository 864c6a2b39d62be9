${about}#include <stdint.h>
#include "ehlib_controller.h"
#define N ${period}
#define L ${preview}
#define WIDTH ${width}
#define H ${reach}
#define RING ${ring}
#define MEMBERS ${members}
#define NEAREST ${nearest}
#define WATCHDOG ${watchdog}
#define BOUNDED ${bounded}
#define TRIP_PERIODS 2
#define SENSOR_FAULTS ${sensor_faults}
${tables}
${accessors}
typedef struct {
    unsigned long long k;     /* points since ehlib_init, skipped ones included */
    double e[WIDTH];          /* the last errors: e(k) at k mod WIDTH */
    double u_rep[RING];       /* the repetitive correction: u_rep(k) at k mod RING */
    double w[RING];           /* the corrections w(k) at k mod RING */
    double sum_sq;            /* the squared errors measured in the present period */
    unsigned long count;      /* the points measured in it */
    unsigned int over;        /* periods in a row above the watchdog's threshold */
    unsigned int bad;         /* measurements not finite in the present period */
    int flags;                /* EHLIB_STATUS_* seen since ehlib_init */
    int tripped;              /* the watchdog tripped: the nominal input alone */
    int in_range;             /* the speed is within the family's */
    unsigned int lo, hi;      /* the members scheduled ... */
    double a;                 /* ... and the weight of hi */
} ehlib_state;

size_t ehlib_state_size(void) { return sizeof(ehlib_state); }

static void clear_memory(ehlib_state *s)
{
    unsigned int i;
    for (i = 0; i < WIDTH; i++) s->e[i] = 0.0;
    for (i = 0; i < RING; i++) { s->u_rep[i] = 0.0; s->w[i] = 0.0; }
}

void ehlib_init(void *state)
{
    ehlib_state *s = (ehlib_state *)state;
    s->k = 0;
    clear_memory(s);
    s->sum_sq = 0.0;
    s->count = 0;
    s->over = 0;
    s->bad = 0;
    s->flags = 0;
    s->tripped = 0;
    s->in_range = (MEMBERS == 1);
    s->lo = 0;
    s->hi = 0;
    s->a = 0.0;
}

void ehlib_set_speed(void *state, double revolutions_per_s)
{
#if MEMBERS == 1
    (void)state;
    (void)revolutions_per_s;
#else
    ehlib_state *s = (ehlib_state *)state;
    double v = revolutions_per_s, a;
    unsigned int i = 0;
    if (!(v >= SPEEDS[0] && v <= SPEEDS[MEMBERS - 1])) {      /* outside, or not a number */
        unsigned int end = (v > SPEEDS[MEMBERS - 1]) ? MEMBERS - 1 : 0;
        if (s->in_range) clear_memory(s);
        s->in_range = 0;
        s->lo = end;
        s->hi = end;
        s->a = 0.0;
        s->sum_sq = 0.0;
        s->count = 0;
        s->over = 0;
        return;
    }
#if MEMBERS > 2
    while (i < MEMBERS - 2 && v > SPEEDS[i + 1]) i++;
#endif
    s->in_range = 1;
    a = (v - SPEEDS[i]) / (SPEEDS[i + 1] - SPEEDS[i]);
#if NEAREST
    if (a > 0.5) i = i + 1;
    s->lo = i;
    s->hi = i;
    s->a = 0.0;
#else
    s->lo = i;
    s->hi = i + 1;
    s->a = a;
#endif
#endif
}

int ehlib_status(const void *state)
{
    const ehlib_state *s = (const ehlib_state *)state;
    return s->flags | (s->in_range ? 0 : EHLIB_STATUS_SPEED_OUT_OF_RANGE);
}

#if BOUNDED
static double clamped(ehlib_state *s, double command)
{
    if (command < LOWER || command > UPPER) {
        s->flags |= EHLIB_STATUS_CLAMPED;
        return command < LOWER ? LOWER : UPPER;
    }
    return command;
}
#define CLAMP(s, c) clamped((s), (c))
#else
#define CLAMP(s, c) (c)
#endif

/* at the first point of a period: the watchdog's verdict on the period before */
static void boundary(ehlib_state *s)
{
    if (s->k % N != 0 || s->k == 0) return;
    s->bad = 0;
#if WATCHDOG
    if (s->in_range && !s->tripped && s->count) {
        double limit = THRESHOLD(s);
        s->over = (s->sum_sq > limit * limit * (double)s->count) ? s->over + 1 : 0;
        if (s->over >= TRIP_PERIODS) {
            s->tripped = 1;
            s->flags |= EHLIB_STATUS_WATCHDOG;
        }
    }
#endif
    s->sum_sq = 0.0;
    s->count = 0;
}

/* a point repeated or out of order: the command computed last for it, back samples ago */
static double command_of(ehlib_state *s, unsigned int p, unsigned long long back)
{
    if (s->tripped || !s->in_range) return CLAMP(s, NOMINAL(s, p));
${command_of}}

/* one sample at the point expected: measured, or blind (a point skipped: its error held) */
static double advance(ehlib_state *s, int measured, double y)
{
    unsigned long long k = s->k;
    unsigned int j = (unsigned int)(k % N);
    double error = 0.0;
    s->k = k + 1;
    if (s->tripped || !s->in_range) {
        if (!s->in_range) clear_memory(s);
        return CLAMP(s, NOMINAL(s, j));
    }
    if (measured) {
        error = REFERENCE(s, j) - y;
        s->sum_sq = s->sum_sq + error * error;
        s->count++;
    }
${step}}

double ehlib_step_at(void *state, size_t point, double measured_output)
{
    ehlib_state *s = (ehlib_state *)state;
    unsigned int p, ahead, m;
    int finite = (measured_output - measured_output == 0.0);
    if (point >= (size_t)N) {
        point %= (size_t)N;
        s->flags |= EHLIB_STATUS_POINT_IRREGULAR;
    }
    p = (unsigned int)point;
    if (!finite) s->flags |= EHLIB_STATUS_SENSOR;
    ahead = (p + N - (unsigned int)(s->k % N)) % N;
    if (ahead > N / 2) {                                   /* repeated, or out of order */
        s->flags |= EHLIB_STATUS_POINT_IRREGULAR;
        return command_of(s, p, (unsigned long long)(N - ahead));
    }
    if (ahead) s->flags |= EHLIB_STATUS_POINT_IRREGULAR;
    for (m = 0; m < ahead; m++) {
        boundary(s);
        (void)advance(s, 0, 0.0);
    }
    boundary(s);
    if (!finite) {                                         /* held over, as a point skipped */
        s->bad++;
        if (s->bad >= SENSOR_FAULTS) {
            s->tripped = 1;
            s->flags |= EHLIB_STATUS_WATCHDOG;
        }
        return advance(s, 0, 0.0);
    }
    return advance(s, 1, measured_output);
}

double ehlib_step(void *state, double measured_output)
{
    ehlib_state *s = (ehlib_state *)state;
    return ehlib_step_at(state, (size_t)(s->k % N), measured_output);
}
