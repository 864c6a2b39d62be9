${about}#include <stdint.h>
#include "ehlib_controller.h"
#define N ${period}
#define WIDTH ${width}
#define H ${reach}
#define RING ${ring}
#define MEMBERS ${members}
#define NEAREST ${nearest}
#define WATCHDOG ${watchdog}
#define BOUNDED ${bounded}
#define TRIP_PERIODS 2
#define APPLIED_ROUNDING 1e-9
#define PROBATION 20
#define SENSOR_FAULTS ${sensor_faults}
#define RAMP ${ramp}
#define LEARNING ${learning}
#define OUTSIDE_NEAREST ${outside_nearest}
${tables}
${accessors}
typedef struct {
    unsigned long long k;     /* points since ehlib_init, skipped ones included */
    unsigned long long since; /* points since ehlib_init (or a rearm without a snapshot) */
    double e[WIDTH];          /* the last errors: e(k) at k mod WIDTH */
    double u_rep[RING];       /* the repetitive correction: u_rep(k) at k mod RING */
    double w[RING];           /* the corrections w(k) at k mod RING */
    double cur[N];            /* the correction kept at each point, this period */
    double good[N];           /* ... in the last period that passed the watchdog */
    int has_good;             /* such a period was seen */
    unsigned int probation;   /* periods left in which a trip latches for good */
    int latched;              /* tripped within the probation: no rearm until init */
    double sum_sq;            /* the squared errors measured in the present period */
    unsigned long count;      /* the points measured in it */
    unsigned int over;        /* periods in a row above the watchdog's threshold */
    unsigned int bad;         /* measurements not finite in the present period */
    unsigned int events;      /* points irregular in the present period */
    unsigned int limited;     /* inputs applied otherwise than commanded in it */
    int last_learns;          /* ... and the memory keeps what was applied */
    unsigned long irregular;  /* points irregular since last read */
    int safe;                 /* tripped, and the last period under the fallback healthy */
    int has_last;             /* the last command is the law's (ehlib_applied) ... */
    unsigned int last_slot, last_j;
    double last_base, last_ff, last_command;
    int flags;                /* EHLIB_STATUS_* seen since ehlib_init */
    int tripped;              /* the watchdog tripped: the nominal input alone */
    int in_range;             /* the law runs (a speed within the family's, or nearest) */
    int out_of_range;         /* the speed is outside the family's, or not set */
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
    unsigned int j;
    s->k = 0;
    s->since = 0;
    clear_memory(s);
    for (j = 0; j < N; j++) { s->cur[j] = 0.0; s->good[j] = 0.0; }
    s->has_good = 0;
    s->probation = 0;
    s->latched = 0;
    s->events = 0;
    s->limited = 0;
    s->last_learns = 0;
    s->irregular = 0;
    s->safe = 0;
    s->has_last = 0;
    s->last_slot = 0;
    s->last_j = 0;
    s->last_base = 0.0;
    s->last_ff = 0.0;
    s->last_command = 0.0;
    s->sum_sq = 0.0;
    s->count = 0;
    s->over = 0;
    s->bad = 0;
    s->flags = 0;
    s->tripped = 0;
    s->in_range = (MEMBERS == 1);
    s->out_of_range = (MEMBERS != 1);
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
        s->out_of_range = 1;
#if OUTSIDE_NEAREST
        if (v == v) {
            s->in_range = 1;
            s->lo = end;
            s->hi = end;
            s->a = 0.0;
            return;
        }
#endif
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
    s->out_of_range = 0;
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
    return s->flags | (s->out_of_range ? EHLIB_STATUS_SPEED_OUT_OF_RANGE : 0)
        | (s->irregular ? EHLIB_STATUS_POINT_IRREGULAR : 0)
        | ((s->tripped && s->safe && !s->latched) ? EHLIB_STATUS_REARM_SAFE : 0);
}

unsigned long ehlib_irregular_points(void *state)
{
    ehlib_state *s = (ehlib_state *)state;
    unsigned long count = s->irregular;
    s->irregular = 0;
    return count;
}

int ehlib_rearm(void *state)
{
    ehlib_state *s = (ehlib_state *)state;
    unsigned long long t, k = s->k;
    unsigned int j;
    if (!s->tripped) return 0;
    s->tripped = 0;
    s->safe = 0;
    s->probation = PROBATION;
    s->flags &= ~EHLIB_STATUS_WATCHDOG;
    s->over = 0;
    s->bad = 0;
    s->sum_sq = 0.0;
    s->count = 0;
    s->has_last = 0;
    clear_memory(s);
    if (!s->has_good) {
        s->since = 0;
        for (j = 0; j < N; j++) s->cur[j] = 0.0;
        return 1;
    }
    for (t = (k > (unsigned long long)(N + H) ? k - N - H : 0); t < k; t++)
        s->u_rep[t % RING] = s->good[t % N];
    for (j = 0; j < N; j++) s->cur[j] = s->good[j];
    return 1;
}

void ehlib_applied(void *state, double value)
{
    ehlib_state *s = (ehlib_state *)state;
    double kept, d, c;
    if (!s->has_last) return;
    s->has_last = 0;
    if (!(value - value == 0.0)) {                  /* not finite: ignored, flagged */
        s->flags |= EHLIB_STATUS_INPUT_LIMITED;
        s->limited++;
        return;
    }
    c = s->last_command;
    d = value - c;
    if (d < 0.0) d = -d;
    if (!(d > APPLIED_ROUNDING * (1.0 + (c >= 0.0 ? c : -c)))) return;   /* the command */
    s->flags |= EHLIB_STATUS_INPUT_LIMITED;
    s->limited++;
    if (LEARNING || !s->last_learns) return;       /* no memory: the fallback's command */
    kept = (value - s->last_base) - s->last_ff;
    s->u_rep[s->last_slot] = kept;
    s->cur[s->last_j] = kept;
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

/* at the first point of a period: the watchdog's verdict on the period before, the snapshot
   of a period that passed it, and (tripped) whether a rearm is safe */
static void boundary(ehlib_state *s)
{
    if (s->k % N != 0 || s->k == 0) return;
    if (s->tripped) {
        s->safe = (s->bad == 0 && s->events == 0 && s->limited == 0 && s->count > 0
                   && s->in_range);
    }
#if WATCHDOG
    else if (s->in_range && s->count) {
        int healthy = (s->bad == 0 && s->events == 0 && s->limited == 0 && s->count > 0);
        double limit = THRESHOLD(s);
        int above = (s->sum_sq > limit * limit * (double)s->count);
        {
            s->over = above ? s->over + 1 : 0;
            if (s->over >= TRIP_PERIODS) {
                s->tripped = 1;
                s->safe = 0;
                s->flags |= EHLIB_STATUS_WATCHDOG;
                if (s->probation) s->latched = 1;
            } else if (healthy && !above) {
                unsigned int j;
                for (j = 0; j < N; j++) s->good[j] = s->cur[j];
                s->has_good = 1;
            }
        }
        if (s->probation) s->probation--;
    }
#endif
    s->bad = 0;
    s->events = 0;
    s->limited = 0;
    s->sum_sq = 0.0;
    s->count = 0;
}

/* the feedforward of point j ramped in over RAMP points after ehlib_init */
static double ramped(const ehlib_state *s, unsigned int j, unsigned long long since)
{
    double ff = FF(s, j);
    (void)s;
#if RAMP > 0
    if (since < (unsigned long long)RAMP) ff = ((double)since / (double)RAMP) * ff;
#else
    (void)since;
#endif
    return ff;
}

/* a point repeated or out of order: the command computed last for it, back samples ago */
static double command_of(ehlib_state *s, unsigned int p, unsigned long long back)
{
    double ff;
    if (s->tripped || !s->in_range) return CLAMP(s, NOMINAL(s, p));
    ff = ramped(s, p, s->since >= back ? s->since - back : 0);
${command_of}}

/* one sample at the point expected: measured, or blind (a point skipped: its error held) */
static double advance(ehlib_state *s, int measured, double y)
{
    unsigned long long k = s->k, since = s->since;
    unsigned int j = (unsigned int)(k % N);
    double error = 0.0, ff;
    s->k = k + 1;
    s->since = since + 1;
    s->has_last = 0;
    if (measured) {
        error = REFERENCE(s, j) - y;
        s->sum_sq = s->sum_sq + error * error;
        s->count++;
    }
    if (s->tripped || !s->in_range) {
        double command;
        if (!s->in_range) clear_memory(s);
        command = CLAMP(s, NOMINAL(s, j));
        s->has_last = 1;
        s->last_learns = 0;
        s->last_j = j;
        s->last_base = NOMINAL(s, j);
        s->last_ff = 0.0;
        s->last_command = command;
        return command;
    }
    ff = ramped(s, j, since);
${step}}

double ehlib_step_at(void *state, size_t point, double measured_output)
{
    ehlib_state *s = (ehlib_state *)state;
    unsigned int p, ahead, m;
    int finite = (measured_output - measured_output == 0.0);
    if (point >= (size_t)N) {
        point %= (size_t)N;
        s->irregular++;
        s->events++;
    }
    p = (unsigned int)point;
    if (!finite) s->flags |= EHLIB_STATUS_SENSOR;
    ahead = (p + N - (unsigned int)(s->k % N)) % N;
    if (ahead > N / 2) {                                   /* repeated, or out of order */
        s->irregular++;
        s->events++;
        s->has_last = 0;
        return command_of(s, p, (unsigned long long)(N - ahead));
    }
    if (ahead) {
        s->irregular++;
        s->events++;
    }
    for (m = 0; m < ahead; m++) {
        boundary(s);
        (void)advance(s, 0, 0.0);
    }
    boundary(s);
    if (!finite) {                                         /* held over, as a point skipped */
        s->bad++;
        if (s->bad >= SENSOR_FAULTS && !s->tripped) {
            s->tripped = 1;
            s->safe = 0;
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
