/* NavigationSensors: GNSS, gyro compass, rate-of-turn sensor and speed log, each sampled on its own grid,
 * with seeded white noise, Gauss-Markov biases, a GNSS latency and GNSS dropouts (see the FMU's
 * documentation). The state holds clocks, biases, the shown values and the GNSS samples in flight. */
#include <math.h>

#include "NavigationSensors_variables.h"
#include "gauss_markov.h"

enum {
    STREAM_GNSS_NOISE_X = 1,
    STREAM_GNSS_NOISE_Y,
    STREAM_GNSS_BIAS_X,
    STREAM_GNSS_BIAS_Y,
    STREAM_GNSS_FIX,
    STREAM_GYRO_NOISE,
    STREAM_GYRO_BIAS,
    STREAM_ROT_NOISE,
    STREAM_LOG_NOISE
};

/* Every sensor's state begins with its sampling clock: the time since its last grid time and that grid
 * time's index k. */
enum { CLOCK_ELAPSED, CLOCK_INDEX, CLOCK_SIZE };
enum { GNSS_FIX = CLOCK_SIZE, GNSS_BIAS_X, GNSS_BIAS_Y, GNSS_SHOWN_X, GNSS_SHOWN_Y, GNSS_SHOWN_VALID, GNSS_QUEUE_FIRST,
       GNSS_QUEUE_LENGTH, GNSS_SIZE };
enum { SLOT_INDEX, SLOT_X, SLOT_Y, SLOT_FIX, SLOT_SIZE, QUEUE_SLOTS = 16 };
enum { GYRO_BIAS = CLOCK_SIZE, GYRO_SHOWN, GYRO_SIZE };
enum { SHOWN = CLOCK_SIZE, SCALAR_SENSOR_SIZE };

/* The samples in flight can number latency / period + 2 while a step takes and releases them. */
#define MAX_LATENCY_PERIODS (QUEUE_SLOTS - 2)
/* A communication step of more sensor samples than this is refused rather than taking minutes. */
#define MAX_SAMPLES_PER_STEP 1.0e5
/* Sample indices are counted in doubles, exactly up to 2^53. */
#define MAX_SAMPLE_INDEX 9007199254740992.0

typedef char state_sizes_agree[(int)STATE_gnss_SIZE == (int)GNSS_SIZE &&
                               (int)STATE_gnss_queue_SIZE == (int)(QUEUE_SLOTS * SLOT_SIZE) &&
                               (int)STATE_gyro_SIZE == (int)GYRO_SIZE &&
                               (int)STATE_rot_SIZE == (int)SCALAR_SENSOR_SIZE &&
                               (int)STATE_speed_log_SIZE == (int)SCALAR_SENSOR_SIZE ? 1 : -1];

struct model_derived { /* NavigationSensors_derived */
    gauss_markov_step gnss_bias, gyro_bias;
    double p_dropout, p_recovery; /* per GNSS sample: losing a fix, regaining it */
};

static gauss_markov_step bias_step(double std, double time_constant, double period)
{
    const gauss_markov_parameters bias = {0.0, std, time_constant, HUGE_VAL}; /* unbounded about zero */
    return gauss_markov_step_of(&bias, period);
}

int initialize(const NavigationSensors_parameters *p, NavigationSensors_derived *d, fmu_diagnostics *g)
{
    if (p->gnss_latency > MAX_LATENCY_PERIODS * p->gnss_period) {
        fmu_fail(g, "gnss_latency = %g s is %g GNSS periods (gnss_period = %g s); at most %d periods of samples can "
                 "be in flight", p->gnss_latency, p->gnss_latency / p->gnss_period, p->gnss_period,
                 MAX_LATENCY_PERIODS);
        return 1;
    }
    d->gnss_bias = bias_step(p->gnss_bias_std, p->gnss_bias_time_constant, p->gnss_period);
    d->gyro_bias = bias_step(p->gyro_bias_std, p->gyro_bias_time_constant, p->gyro_period);
    d->p_dropout = -expm1(-p->gnss_dropout_rate * p->gnss_period);
    d->p_recovery = -expm1(-p->gnss_period / p->gnss_dropout_duration);
    return 0;
}

static random_stream stream(const NavigationSensors_parameters *p, unsigned id) { return random_stream_of(p->seed, id); }

/* A bias at sample k from its value at k - 1; sample 0 draws it from the stationary distribution. */
static double bias_at(const gauss_markov_step *step, double std, random_stream s, double previous, double k)
{
    const double n = random_normal(s, (uint64_t)k);
    return k == 0.0 ? std * n : step->phi * previous + step->innovation_std * n;
}

/* Whether the receiver has a fix at sample k, given sample k - 1 (a two-state Markov chain). */
static double fix_at(const NavigationSensors_derived *d, random_stream s, double previous, double k)
{
    const double u = random_uniform(s, (uint64_t)k);
    if (k == 0.0) return 1.0;
    return previous != 0.0 ? (double)(u >= d->p_dropout) : (double)(u < d->p_recovery);
}

static double white(double std, random_stream s, double k) { return std * random_normal(s, (uint64_t)k); }

static double compass(double angle)
{
    const double two_pi = 6.283185307179586476925;
    const double wrapped = fmod(angle, two_pi);
    return wrapped < 0.0 ? wrapped + two_pi : wrapped;
}

/* Moves a sensor's clock on by h and returns how many of its grid times the step reached (ended at or
 * after, to rounding: a step that ends on a grid time within 1e-9 periods is on it). */
static double reach(double clock[CLOCK_SIZE], double period, double h)
{
    const double tolerance = 1e-9 * period;
    const double n = floor((clock[CLOCK_ELAPSED] + h + tolerance) / period);
    clock[CLOCK_ELAPSED] += h - n * period;
    if (clock[CLOCK_ELAPSED] < tolerance) clock[CLOCK_ELAPSED] = 0.0;
    clock[CLOCK_INDEX] += n;
    return n;
}

static int too_many_samples(const double clock[CLOCK_SIZE], double period, double h, const char *period_name,
                            fmu_diagnostics *g)
{
    if ((clock[CLOCK_ELAPSED] + h) / period <= MAX_SAMPLES_PER_STEP) return 0;
    fmu_fail(g, "a step of %g s spans more than %g samples of %s = %g s: take shorter communication steps, or "
             "a longer %s", h, MAX_SAMPLES_PER_STEP, period_name, period, period_name);
    return 1;
}

/* ---- GNSS ---- */

static double *slot(double *queue, const double *gnss, double i)
{
    return queue + SLOT_SIZE * (((int)gnss[GNSS_QUEUE_FIRST] + (int)i) % QUEUE_SLOTS);
}

/* Sample k of the position; the fix chain and the biases must already be at sample k. */
static void gnss_measure(const NavigationSensors_parameters *p, const double *gnss, const NavigationSensors_inputs *in,
                         double k, double *north, double *east)
{
    *north = in->x + gnss[GNSS_BIAS_X] + white(p->gnss_noise_std, stream(p, STREAM_GNSS_NOISE_X), k);
    *east = in->y + gnss[GNSS_BIAS_Y] + white(p->gnss_noise_std, stream(p, STREAM_GNSS_NOISE_Y), k);
}

static void gnss_show(double *gnss, double north, double east, double fix)
{
    if (fix != 0.0) {
        gnss[GNSS_SHOWN_X] = north;
        gnss[GNSS_SHOWN_Y] = east;
    }
    gnss[GNSS_SHOWN_VALID] = fix;
}

/* Shows, in order, every sample in flight whose latency has passed by the end of the step. */
static void gnss_release(const NavigationSensors_parameters *p, double *gnss, double *queue)
{
    const double tolerance = 1e-9 * p->gnss_period;
    while (gnss[GNSS_QUEUE_LENGTH] > 0.0) {
        const double *first = slot(queue, gnss, 0.0);
        const double age = (gnss[CLOCK_INDEX] - first[SLOT_INDEX]) * p->gnss_period + gnss[CLOCK_ELAPSED];
        if (age < p->gnss_latency - tolerance) return;
        gnss_show(gnss, first[SLOT_X], first[SLOT_Y], first[SLOT_FIX]);
        gnss[GNSS_QUEUE_FIRST] = (double)(((int)gnss[GNSS_QUEUE_FIRST] + 1) % QUEUE_SLOTS);
        gnss[GNSS_QUEUE_LENGTH] -= 1.0;
    }
}

static void gnss_step(const NavigationSensors_parameters *p, const NavigationSensors_derived *d,
                      const NavigationSensors_inputs *in, double *gnss, double *queue, double h)
{
    const double before = gnss[CLOCK_INDEX], n = reach(gnss, p->gnss_period, h);
    double i;
    for (i = 1.0; i <= n; i += 1.0) {
        const double k = before + i;
        double *entry = slot(queue, gnss, gnss[GNSS_QUEUE_LENGTH]);
        gnss[GNSS_FIX] = fix_at(d, stream(p, STREAM_GNSS_FIX), gnss[GNSS_FIX], k);
        gnss[GNSS_BIAS_X] = bias_at(&d->gnss_bias, p->gnss_bias_std, stream(p, STREAM_GNSS_BIAS_X), gnss[GNSS_BIAS_X], k);
        gnss[GNSS_BIAS_Y] = bias_at(&d->gnss_bias, p->gnss_bias_std, stream(p, STREAM_GNSS_BIAS_Y), gnss[GNSS_BIAS_Y], k);
        entry[SLOT_INDEX] = k;
        entry[SLOT_FIX] = gnss[GNSS_FIX];
        gnss_measure(p, gnss, in, k, &entry[SLOT_X], &entry[SLOT_Y]);
        gnss[GNSS_QUEUE_LENGTH] += 1.0;
        gnss_release(p, gnss, queue);
    }
    gnss_release(p, gnss, queue);
}

/* ---- heading, rate of turn, speed ---- */

static double gyro_measure(const NavigationSensors_parameters *p, const double *gyro, const NavigationSensors_inputs *in,
                           double k)
{
    return compass(in->psi + gyro[GYRO_BIAS] + white(p->gyro_noise_std, stream(p, STREAM_GYRO_NOISE), k));
}

static void gyro_step(const NavigationSensors_parameters *p, const NavigationSensors_derived *d,
                      const NavigationSensors_inputs *in, double *gyro, double h)
{
    const double before = gyro[CLOCK_INDEX], n = reach(gyro, p->gyro_period, h);
    double i;
    for (i = 1.0; i <= n; i += 1.0)
        gyro[GYRO_BIAS] = bias_at(&d->gyro_bias, p->gyro_bias_std, stream(p, STREAM_GYRO_BIAS), gyro[GYRO_BIAS],
                                  before + i);
    if (n >= 1.0) gyro[GYRO_SHOWN] = gyro_measure(p, gyro, in, before + n);
}

/* A sensor with white noise only: the last sample a step reaches is the one shown. */
static void scalar_step(double *sensor, double period, double truth, double std, random_stream s, double h)
{
    if (reach(sensor, period, h) > 0.0) sensor[SHOWN] = truth + white(std, s, sensor[CLOCK_INDEX]);
}

/* ---- the model ---- */

/* Sample 0 of every sensor from the given inputs, with the biases seed() drew. */
static void first_samples(const NavigationSensors_parameters *p, const NavigationSensors_inputs *in, const double *x,
                          NavigationSensors_outputs *first)
{
    gnss_measure(p, x + STATE_gnss, in, 0.0, &first->gnss_x, &first->gnss_y);
    first->gnss_valid = 1; /* the receiver starts with a fix */
    first->gyro_psi = gyro_measure(p, x + STATE_gyro, in, 0.0);
    first->rot_r = in->r + white(p->rot_noise_std, stream(p, STREAM_ROT_NOISE), 0.0);
    first->log_speed = in->sog + white(p->log_noise_std, stream(p, STREAM_LOG_NOISE), 0.0);
}

/* A clock on its grid, counting from 0 where a double counts exactly. */
static int clock_reachable(const double clock[CLOCK_SIZE], double period)
{
    return clock[CLOCK_ELAPSED] >= 0.0 && clock[CLOCK_ELAPSED] <= period && clock[CLOCK_INDEX] >= 0.0 &&
           clock[CLOCK_INDEX] <= MAX_SAMPLE_INDEX && clock[CLOCK_INDEX] == floor(clock[CLOCK_INDEX]);
}

static int whole_in(double value, double low, double high)
{
    return value >= low && value <= high && value == floor(value);
}

/* What no step leaves in the state, and a crafted or damaged FMU state may hold: a clock off its grid, a
 * sample index past what a double counts, a queue beyond its slots, a flag neither 0 nor 1. The layer sees
 * only that such values are finite; stepping them would index outside the queue or count without end. */
static int state_reachable(const NavigationSensors_parameters *p, const double *x)
{
    const double *gnss = x + STATE_gnss;
    return clock_reachable(gnss, p->gnss_period) && clock_reachable(x + STATE_gyro, p->gyro_period) &&
           clock_reachable(x + STATE_rot, p->rot_period) && clock_reachable(x + STATE_speed_log, p->log_period) &&
           whole_in(gnss[GNSS_QUEUE_FIRST], 0.0, QUEUE_SLOTS - 1) &&
           whole_in(gnss[GNSS_QUEUE_LENGTH], 0.0, QUEUE_SLOTS) &&
           whole_in(gnss[GNSS_FIX], 0.0, 1.0) && whole_in(gnss[GNSS_SHOWN_VALID], 0.0, 1.0) &&
           whole_in(x[STATE_started], 0.0, 1.0);
}

int advance(const NavigationSensors_parameters *p, const NavigationSensors_derived *d,
            const NavigationSensors_inputs *in, double *x, double h, double *cache, fmu_diagnostics *g)
{
    (void)cache;
    if (!state_reachable(p, x)) {
        fmu_fail(g, "the state holds a sampling clock, GNSS queue or flag that no step reaches (a crafted or "
                    "damaged FMU state); it is not stepped");
        return 1;
    }
    if (too_many_samples(x + STATE_gnss, p->gnss_period, h, "gnss_period", g) ||
        too_many_samples(x + STATE_gyro, p->gyro_period, h, "gyro_period", g) ||
        too_many_samples(x + STATE_rot, p->rot_period, h, "rot_period", g) ||
        too_many_samples(x + STATE_speed_log, p->log_period, h, "log_period", g))
        return 1;
    if (x[STATE_started] == 0.0) {
        NavigationSensors_outputs first;
        first_samples(p, in, x, &first);
        gnss_show(x + STATE_gnss, first.gnss_x, first.gnss_y, 1.0);
        x[STATE_gyro + GYRO_SHOWN] = first.gyro_psi;
        x[STATE_rot + SHOWN] = first.rot_r;
        x[STATE_speed_log + SHOWN] = first.log_speed;
        x[STATE_started] = 1.0;
    }
    gnss_step(p, d, in, x + STATE_gnss, x + STATE_gnss_queue, h);
    gyro_step(p, d, in, x + STATE_gyro, h);
    scalar_step(x + STATE_rot, p->rot_period, in->r, p->rot_noise_std, stream(p, STREAM_ROT_NOISE), h);
    scalar_step(x + STATE_speed_log, p->log_period, in->sog, p->log_noise_std, stream(p, STREAM_LOG_NOISE), h);
    return 0;
}

void outputs(const NavigationSensors_parameters *p, const NavigationSensors_derived *d,
             const NavigationSensors_inputs *in, const double *x, NavigationSensors_outputs *out)
{
    (void)d;
    if (x[STATE_started] == 0.0) { /* Initialization Mode: sample 0 of the inputs set now */
        first_samples(p, in, x, out);
        return;
    }
    out->gnss_x = x[STATE_gnss + GNSS_SHOWN_X];
    out->gnss_y = x[STATE_gnss + GNSS_SHOWN_Y];
    out->gnss_valid = x[STATE_gnss + GNSS_SHOWN_VALID] != 0.0;
    out->gyro_psi = x[STATE_gyro + GYRO_SHOWN];
    out->rot_r = x[STATE_rot + SHOWN];
    out->log_speed = x[STATE_speed_log + SHOWN];
}

void seed(const NavigationSensors_parameters *p, const NavigationSensors_derived *d,
          const NavigationSensors_outputs *start, double *x)
{
    size_t i;
    (void)start;
    for (i = 0; i < NavigationSensors_N_STATES; i++) x[i] = 0.0; /* clocks at grid time 0, queue empty */
    x[STATE_gnss + GNSS_FIX] = fix_at(d, stream(p, STREAM_GNSS_FIX), 0.0, 0.0);
    x[STATE_gnss + GNSS_BIAS_X] = bias_at(&d->gnss_bias, p->gnss_bias_std, stream(p, STREAM_GNSS_BIAS_X), 0.0, 0.0);
    x[STATE_gnss + GNSS_BIAS_Y] = bias_at(&d->gnss_bias, p->gnss_bias_std, stream(p, STREAM_GNSS_BIAS_Y), 0.0, 0.0);
    x[STATE_gyro + GYRO_BIAS] = bias_at(&d->gyro_bias, p->gyro_bias_std, stream(p, STREAM_GYRO_BIAS), 0.0, 0.0);
}

/* What the layer calls (fmu_model.h). */
const fmu_model_hooks model_hooks = {
    .derived_size = sizeof(NavigationSensors_derived),
    .initialize = initialize,
    .advance = advance,
    .outputs = outputs,
    .seed = seed,
};
