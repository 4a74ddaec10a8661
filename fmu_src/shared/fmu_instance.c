/* The version-independent core of the FMI layer (fmu_instance.h), written once for every vesselfmu FMU.
 *
 * All that an instance is lives in one contiguous, pointer-free data block: a clock header followed by the
 * sections of fmu_model.h and the model's derived data. That single fact gives a reset (copy back the block
 * as it was after instantiation), FMU states (copy the block) and their serialization (the block plus a
 * checked header) without any model-specific code, and lets a state saved in one process restore in
 * another. */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmu_instance.h"
#include "dopri5.h"
#include "rk4.h"

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

/* ---- log categories ---- */

/* logStatusError and logStatusWarning carry errors and warnings, logCalls traces every FMI call. */
enum { CATEGORY_ERROR, CATEGORY_WARNING, CATEGORY_CALLS };
const char *const fmu_log_category_names[FMU_N_LOG_CATEGORIES] = {"logStatusError", "logStatusWarning", "logCalls"};

/* ---- the data block ---- */

/* First part of the data block: what the FMU knows about time and its own life cycle. */
typedef struct {
    double time;
    double stop_time;
    double last_successful_time;
    double next_step; /* the adaptive solver's proposal for its next step, carried between steps */
    int stop_time_defined;
    int terminated;
    int phase;
    int initialized; /* 1 from the end of initialization to a reset, in the error state too: every
                      * output is then computed from the state, which every step keeps finite */
    double tolerance; /* the relative tolerance the master gave (0: none), of its solver in Model Exchange */
} clock_header;

/* Scratch, in units of the state size: the integrator's vectors (9 for Dormand-Prince, 5 for RK4),
 * then a copy of the state taken before each step, then room for one output section (scratch_outputs),
 * for the derivatives of the state (scratch_derivatives), for two input sections (scratch_inputs) and for a
 * second output section (scratch_outputs_back). */
#define WORK_SAVED DOPRI5_WORK_VECTORS
#define WORK_OUTPUTS (WORK_SAVED + 1u)

#define BLOCK_ALIGN 16u
#define ALIGN_UP(n) (((n) + (BLOCK_ALIGN - 1u)) & ~(size_t)(BLOCK_ALIGN - 1u))

/* Why a model function failed, as it said through fmu_fail; the layer decides where to log it. */
struct fmu_diagnostics {
    int failed;
    char message[900]; /* the first reason given */
};

static void clear(fmu_diagnostics *diagnostics)
{
    diagnostics->failed = 0;
    diagnostics->message[0] = '\0';
}

static clock_header *clock_of(const fmu_instance *inst) { return (clock_header *)(void *)inst->block; }
static void *section(const fmu_instance *inst, fmu_section s) { return inst->block + inst->section_offset[s]; }
static void *derived(const fmu_instance *inst) { return inst->block + inst->derived_offset; }
static double *states(const fmu_instance *inst) { return (double *)section(inst, FMU_SECTION_STATES); }
static const fmu_solver_settings *solver(const fmu_instance *inst)
{
    return (const fmu_solver_settings *)section(inst, FMU_SECTION_SOLVER);
}

int fmu_phase(const fmu_instance *inst) { return clock_of(inst)->phase; }
void fmu_set_phase(fmu_instance *inst, int phase) { clock_of(inst)->phase = phase; }

/* The phases an instance of `interface` can be in. */
static int phases_of(fmu_interface interface)
{
    const int common = FMU_INSTANTIATED | FMU_INITIALIZATION | FMU_TERMINATED | FMU_ERROR_STATE;
    return common | (interface == FMU_MODEL_EXCHANGE ? FMU_EVENT | FMU_CONTINUOUS_TIME : FMU_STEP);
}

static const char *phase_name(const fmu_instance *inst, int p)
{
    int k;
    for (k = 0; k < FMU_N_PHASES; k++)
        if (p == 1 << k) return inst->host->phase_names[k];
    return "unknown";
}

/* ---- logging: errors always, the rest by category ---- */

static void emit(fmu_instance *inst, fmu_status status, int category_index, const char *message)
{
    inst->host->log(inst, status, fmu_log_category_names[category_index], message);
}

/* "function: message", the form of every error and warning line. */
static void format_line(char line[1024], const char *function, const char *format, va_list args)
{
    char message[900];
    vsnprintf(message, sizeof message, format, args);
    snprintf(line, 1024, "%s: %s", function, message);
}

fmu_status fmu_error(fmu_instance *inst, const char *function, const char *format, ...)
{
    char line[1024];
    va_list args;
    va_start(args, format);
    format_line(line, function, format, args);
    va_end(args);
    /* Every error leaves the instance in the FMI error state: only a reset, a restored FMU state
     * or freeing the instance continues from here (FMI 2.0 section 2.1.3). */
    clock_of(inst)->phase = FMU_ERROR_STATE;
    if (inst->log_categories & FMU_LOG_ERROR) emit(inst, FMU_ERROR, CATEGORY_ERROR, line);
    return FMU_ERROR;
}

fmu_status fmu_warning(fmu_instance *inst, fmu_status status, const char *function, const char *format, ...)
{
    char line[1024];
    va_list args;
    va_start(args, format);
    format_line(line, function, format, args);
    va_end(args);
    if (inst->log_categories & FMU_LOG_WARNING) emit(inst, status, CATEGORY_WARNING, line);
    return status;
}

void fmu_log_call(fmu_instance *inst, const char *format, ...)
{
    char message[1024];
    va_list args;
    if (!(inst->log_categories & FMU_LOG_CALLS)) return;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    emit(inst, FMU_OK, CATEGORY_CALLS, message);
}

void fmu_fail(fmu_diagnostics *diagnostics, const char *format, ...)
{
    va_list args;
    if (diagnostics->failed) return;
    va_start(args, format);
    vsnprintf(diagnostics->message, sizeof diagnostics->message, format, args);
    va_end(args);
    diagnostics->failed = 1;
}

fmu_status fmu_set_debug_logging(fmu_instance *inst, const char *function, int logging_on, size_t n_categories,
                                 const char *const categories[], unsigned always)
{
    size_t i, k;
    unsigned mask = 0;
    fmu_status status = FMU_OK;
    if (n_categories > 0 && !categories)
        return fmu_error(inst, function, "argument categories is NULL for %u values", (unsigned)n_categories);
    if (n_categories == 0) mask = (1u << FMU_N_LOG_CATEGORIES) - 1u;
    for (i = 0; i < n_categories; i++) {
        for (k = 0; k < FMU_N_LOG_CATEGORIES; k++)
            if (categories[i] && strcmp(categories[i], fmu_log_category_names[k]) == 0) break;
        if (k == FMU_N_LOG_CATEGORIES)
            status = fmu_warning(inst, FMU_WARNING, function, "unknown log category \"%s\" is ignored",
                                 categories[i] ? categories[i] : "(null)");
        else
            mask |= 1u << k;
    }
    if (logging_on) inst->log_categories |= mask;
    else inst->log_categories &= ~mask;
    inst->log_categories |= always;
    return status;
}

/* ---- argument and state checks ---- */

int fmu_has_model_exchange(void) { return fmu_model_definition.hooks->derivatives != NULL; }

fmu_status fmu_check_call(fmu_instance *inst, const char *function, int allowed, fmu_interface interface)
{
    static const char *const names[] = {"Co-Simulation", "Model Exchange"};
    if (inst->interface != interface)
        return fmu_error(inst, function, "illegal call: instance %s was instantiated for %s, and %s is a function "
                         "of %s", inst->name, names[inst->interface], function, names[interface]);
    return fmu_check_phase(inst, function, allowed);
}

fmu_status fmu_check_phase(fmu_instance *inst, const char *function, int allowed)
{
    if (!(clock_of(inst)->phase & allowed))
        return fmu_error(inst, function, "illegal call in state %s", phase_name(inst, clock_of(inst)->phase));
    fmu_log_call(inst, "%s", function);
    return FMU_OK;
}

#define REQUIRE_ARRAY(pointer, count, function)                                              \
    if ((count) > 0 && !(pointer))                                                            \
    return fmu_error(inst, function, "argument %s is NULL for %u values", #pointer, (unsigned)(count))

static const fmu_variable *find_variable(const fmu_instance *inst, unsigned vr)
{
    /* The generated table is sorted by value reference. */
    size_t lo = 0, hi = inst->model->n_variables;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        unsigned v = inst->model->variables[mid].value_reference;
        if (v == vr) return &inst->model->variables[mid];
        if (v < vr) lo = mid + 1; else hi = mid;
    }
    return NULL;
}

static const char *type_name(fmu_type t)
{
    return t == FMU_REAL ? "Real" : t == FMU_INTEGER ? "Integer" : "Boolean";
}

static const char *causality_name(fmu_causality c)
{
    switch (c) {
    case FMU_PARAMETER: return "parameter";
    case FMU_INPUT: return "input";
    case FMU_OUTPUT: return "output";
    default: return "local";
    }
}

static const char *variability_name(fmu_variability v)
{
    switch (v) {
    case FMU_FIXED: return "fixed";
    case FMU_TUNABLE: return "tunable";
    case FMU_DISCRETE: return "discrete";
    default: return "continuous";
    }
}

static const fmu_variable *lookup(fmu_instance *inst, const char *function, unsigned vr, fmu_type type)
{
    const fmu_variable *var = find_variable(inst, vr);
    if (!var) {
        fmu_error(inst, function, "unknown value reference %u", vr);
        return NULL;
    }
    if (var->type != type) {
        fmu_error(inst, function, "variable %s (value reference %u) is of type %s, not %s", var->name, vr,
                  type_name(var->type), type_name(type));
        return NULL;
    }
    return var;
}

fmu_status fmu_refuse_type(fmu_instance *inst, const char *function, const char *type_name, const unsigned vr[],
                           size_t nvr, const void *values)
{
    REQUIRE_ARRAY(vr, nvr, function);
    REQUIRE_ARRAY(values, nvr, function);
    if (nvr > 0) return fmu_error(inst, function, "unknown %s value reference %u", type_name, vr[0]);
    return FMU_OK;
}

static void *location(const fmu_instance *inst, const fmu_variable *var)
{
    return (unsigned char *)section(inst, var->section) + var->offset;
}

/* Which variables may be set in which state (FMI 2.0 sections 3.2.3 and 4.2.4, FMI 3.0 alike). */
static int settable(const fmu_variable *var, int p)
{
    /* Inputs before initialization are a deliberate leniency: FMI 2.0.1 forbids them in the
     * instantiated state, but fmpy and other masters set input start values there. */
    if (p & (FMU_INSTANTIATED | FMU_INITIALIZATION))
        return var->initial == FMU_INITIAL_EXACT || var->causality == FMU_INPUT;
    if (p & (FMU_STEP | FMU_EVENT))
        return var->causality == FMU_INPUT || (var->causality == FMU_PARAMETER && var->variability == FMU_TUNABLE);
    /* Continuous-Time Mode: what varies continuously, the continuous inputs and the continuous states */
    if (p & FMU_CONTINUOUS_TIME)
        return var->variability == FMU_CONTINUOUS &&
               (var->causality == FMU_INPUT || var->section == FMU_SECTION_STATES);
    return 0;
}

static double value_in(const fmu_instance *inst, const unsigned char *block, const fmu_variable *var)
{
    const void *p = block + inst->section_offset[var->section] + var->offset;
    if (var->type == FMU_REAL) return *(const double *)p;
    return (double)*(const int *)p;
}

static void apply_start_values(fmu_instance *inst)
{
    size_t i;
    for (i = 0; i < inst->model->n_variables; i++) {
        const fmu_variable *var = &inst->model->variables[i];
        void *p;
        if (var->section == FMU_SECTION_DERIVATIVES) continue; /* not in the block */
        p = location(inst, var);
        if (var->type == FMU_REAL) *(double *)p = var->start;
        else *(int *)p = (int)var->start;
    }
}

static void layout(fmu_instance *inst)
{
    size_t offset = ALIGN_UP(sizeof(clock_header));
    int s;
    for (s = 0; s < FMU_SECTION_COUNT; s++) {
        inst->section_offset[s] = offset;
        offset = ALIGN_UP(offset + inst->model->section_size[s]);
    }
    inst->slopes_offset = offset;
    offset = ALIGN_UP(offset + inst->model->section_size[FMU_SECTION_INPUTS]);
    inst->derived_offset = offset;
    inst->block_size = ALIGN_UP(offset + inst->model->hooks->derived_size);
}

/* ---- what the layer keeps true of a value ---- */

/* Finite and inside the declared bounds (strictly positive where required): what every input, and
 * every start value when initialization ends, must be. The model's initialize() checks what bounds
 * cannot express. */
static int value_allowed(const fmu_variable *var, double value)
{
    return isfinite(value) && value >= var->min && value <= var->max && (!var->must_be_positive || value > 0.0);
}

/* Logs why `value`, which value_allowed refused, is refused for `var`. */
static fmu_status refuse_value(fmu_instance *inst, const char *function, const fmu_variable *var, double value)
{
    if (!isfinite(value))
        return fmu_error(inst, function, "%s %s = %g is not finite", causality_name(var->causality), var->name, value);
    if (value < var->min || value > var->max)
        return fmu_error(inst, function, "%s %s = %.15g is outside its range [%g, %g]", causality_name(var->causality),
                         var->name, value, var->min, var->max);
    return fmu_error(inst, function, "%s %s = %.15g must be > 0", causality_name(var->causality), var->name, value);
}

/* The values a master gives before initialization ends, which the end of initialization judges: the
 * parameters, and the start values of the outputs with initial="exact" (the states follow them). */
static int is_start_value(const fmu_variable *var)
{
    return var->causality == FMU_PARAMETER || (var->causality == FMU_OUTPUT && var->initial == FMU_INITIAL_EXACT);
}

static int is_parameter(const fmu_variable *var) { return var->causality == FMU_PARAMETER; }
static int is_input(const fmu_variable *var) { return var->causality == FMU_INPUT; }

/* The first of the variables `chosen` selects whose value in `block` is not allowed, or NULL. */
static const fmu_variable *first_not_allowed(const fmu_instance *inst, const unsigned char *block,
                                             int (*chosen)(const fmu_variable *))
{
    size_t i;
    for (i = 0; i < inst->model->n_variables; i++) {
        const fmu_variable *var = &inst->model->variables[i];
        if (chosen(var) && !value_allowed(var, value_in(inst, block, var))) return var;
    }
    return NULL;
}

/* Whether the model's initialize() accepts the parameters of `block`, whose derived data it computes
 * on the way; if not, `diagnostics` holds the reason the model gave. */
static int model_accepts_parameters(const fmu_instance *inst, unsigned char *block, fmu_diagnostics *diagnostics)
{
    clear(diagnostics);
    if (!inst->model->hooks->initialize) return 1;
    return inst->model->hooks->initialize((void *)(block + inst->section_offset[FMU_SECTION_PARAMETERS]),
                                          (void *)(block + inst->derived_offset), diagnostics) == 0 &&
           !diagnostics->failed;
}

static const char *model_reason(const fmu_diagnostics *diagnostics)
{
    return diagnostics->failed ? diagnostics->message : "the model's parameters were refused";
}

/* The first Real output of `block` that is not finite, of those the layer keeps finite: the outputs it
 * calculates, and after initialization all of them (those with initial="exact" are start values before). */
static const fmu_variable *first_non_finite_output(const fmu_instance *inst, const unsigned char *block,
                                                   int initialized)
{
    size_t i;
    for (i = 0; i < inst->n_real_outputs; i++) {
        const fmu_variable *var = inst->real_outputs[i];
        if ((initialized || var->initial != FMU_INITIAL_EXACT) && !isfinite(value_in(inst, block, var))) return var;
    }
    return NULL;
}

/* The name of state i, if it is a variable. */
static const char *state_name(const fmu_instance *inst, size_t i)
{
    size_t k;
    for (k = 0; k < inst->model->n_variables; k++) {
        const fmu_variable *var = &inst->model->variables[k];
        if (var->section == FMU_SECTION_STATES && var->offset == i * sizeof(double)) return var->name;
    }
    return "(internal)";
}

/* The index of the first state of `block` that is not finite, or n_states. */
static size_t first_non_finite_state(const fmu_instance *inst, const unsigned char *block)
{
    const double *x = (const double *)(const void *)(block + inst->section_offset[FMU_SECTION_STATES]);
    size_t i;
    for (i = 0; i < inst->model->n_states && isfinite(x[i]); i++) continue;
    return i;
}

/* The part of the scratch a model's advance() may keep a cache in (fmu_model.h): emptied whenever the
 * parameters may have changed under it, so a cache never outlives the data it was computed from. */
static void forget_cache(fmu_instance *inst)
{
    memset(inst->work, 0, WORK_SAVED * inst->model->n_states * sizeof(double));
}

/* Before initialization ends: NULL when the start values set so far are valid, the internal states then
 * seeded from them and the derived data computed, so that what is read then (outputs, states, derivatives)
 * follows from them; else why they are not, written into `why`. */
static const char *invalid_start_values(fmu_instance *inst, char *why, size_t size)
{
    fmu_diagnostics diagnostics;
    const fmu_variable *var = first_not_allowed(inst, inst->block, is_start_value);
    if (var) {
        snprintf(why, size, "%s %s = %.15g is not allowed", causality_name(var->causality), var->name,
                 value_in(inst, inst->block, var));
        return why;
    }
    if (!model_accepts_parameters(inst, inst->block, &diagnostics)) {
        snprintf(why, size, "%s", model_reason(&diagnostics));
        return why;
    }
    if (inst->model->hooks->seed)
        inst->model->hooks->seed(section(inst, FMU_SECTION_PARAMETERS), derived(inst),
                                 section(inst, FMU_SECTION_OUTPUTS), states(inst));
    return NULL;
}

/* How a computation at a state or inputs the master chose fails when the model cannot do it: in Model
 * Exchange a discard (the master's solver may try again with a smaller step), in Co-Simulation an error. */
static fmu_status recoverable(const fmu_instance *inst)
{
    return inst->interface == FMU_MODEL_EXCHANGE ? FMU_DISCARD : FMU_ERROR;
}

/* Logs "function: message" as an error (which stops the instance) or as a discard. */
#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static fmu_status fail_as(fmu_instance *inst, fmu_status severity, const char *function, const char *format, ...)
{
    char message[900];
    va_list args;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    if (severity == FMU_ERROR) return fmu_error(inst, function, "%s", message);
    return fmu_warning(inst, severity, function, "%s", message);
}

/* Outputs are computed into scratch and committed only when finite, so that an output never
 * holds NaN: on failure the previous values stay, and the call fails as `severity` says. */
static fmu_status refresh_outputs(fmu_instance *inst, const char *function, fmu_status severity)
{
    const fmu_model *m = inst->model;
    const int initializing = clock_of(inst)->phase & (FMU_INSTANTIATED | FMU_INITIALIZATION);
    double *scratch = inst->scratch_outputs;
    size_t i;
    if (!m->hooks->outputs || m->section_size[FMU_SECTION_OUTPUTS] == 0) return FMU_OK;
    /* Before initialization ends the start values may still be half set: the outputs are computed only
     * once they are valid. Outputs with initial="exact" are given, not computed: the internal states
     * follow them. */
    if (initializing) {
        /* without a word: the end of initialization reports what is not valid */
        char unreported[900];
        if (invalid_start_values(inst, unreported, sizeof unreported)) return FMU_OK;
    }
    m->hooks->outputs(section(inst, FMU_SECTION_PARAMETERS), derived(inst), section(inst, FMU_SECTION_INPUTS),
                      states(inst), (void *)scratch);
    for (i = 0; i < inst->n_real_outputs; i++) {
        const fmu_variable *var = inst->real_outputs[i];
        double *value = (double *)(void *)((unsigned char *)scratch + var->offset);
        if (initializing && var->initial == FMU_INITIAL_EXACT) *value = *(const double *)location(inst, var);
        if (!isfinite(*value))
            return fail_as(inst, severity, function, "output %s became %g; outputs keep their last finite values",
                           var->name, *value);
    }
    memcpy(section(inst, FMU_SECTION_OUTPUTS), scratch, m->section_size[FMU_SECTION_OUTPUTS]);
    inst->outputs_stale = 0;
    return FMU_OK;
}

/* ---- a block from outside holds only what the layer itself keeps ---- */

/* Communication points computed by a master as t0 + n h and as t + h differ by rounding only. */
static int same_time(double a, double b) { return fabs(a - b) <= 1e3 * DBL_EPSILON * (1.0 + fabs(a) + fabs(b)); }

/* The clock as the layer keeps it in every instance state: the experiment's setup sets a finite time and a
 * stop time not before it, only a step that does not pass the stop time moves the time and the last
 * successful time (together), and only reaching the stop time sets `terminated`; the adaptive solver's
 * proposal is never longer than max_step; `initialized` is 1 after initialization, 0 before it.
 * Returns 1, after logging why, for a clock the layer never keeps. */
static int clock_unreachable(fmu_instance *inst, const char *function, const clock_header *clock, double max_step)
{
    const int p = clock->phase;
    if (p == 0 || (p & (p - 1)) != 0 || !(p & phases_of(inst->interface))) {
        fmu_error(inst, function, "the serialized state holds the instance state %d, which a %s instance never is in",
                  p, inst->interface == FMU_MODEL_EXCHANGE ? "Model Exchange" : "Co-Simulation");
        return 1;
    }
    if (!isfinite(clock->time) || !(clock->last_successful_time == clock->time)) {
        fmu_error(inst, function, "the serialized state holds the time %.17g and the last successful time %.17g, "
                  "which the FMU keeps finite and equal", clock->time, clock->last_successful_time);
        return 1;
    }
    if (clock->stop_time_defined != 0 && clock->stop_time_defined != 1) {
        fmu_error(inst, function, "the serialized state holds stopTimeDefined = %d", clock->stop_time_defined);
        return 1;
    }
    /* A Co-Simulation step never passes the stop time; Model Exchange's time is the master's (fmu_set_time). */
    if (clock->stop_time_defined ? isnan(clock->stop_time) ||
                                       (inst->interface == FMU_CO_SIMULATION && clock->time > clock->stop_time &&
                                        !same_time(clock->time, clock->stop_time))
                                 : clock->stop_time != 0.0) {
        fmu_error(inst, function, "the serialized state holds the stop time %.17g at the time %.17g",
                  clock->stop_time, clock->time);
        return 1;
    }
    if ((clock->terminated != 0 && clock->terminated != 1) ||
        (clock->terminated && !(clock->stop_time_defined && (clock->time >= clock->stop_time ||
                                                              same_time(clock->time, clock->stop_time))))) {
        fmu_error(inst, function, "the serialized state holds terminated = %d at the time %.17g, which has not "
                  "reached a stop time", clock->terminated, clock->time);
        return 1;
    }
    if (!(clock->tolerance == 0.0 || (clock->tolerance > 0.0 && isfinite(clock->tolerance)))) {
        fmu_error(inst, function, "the serialized state holds the tolerance %g", clock->tolerance);
        return 1;
    }
    if (!(clock->next_step == 0.0 || (clock->next_step > 0.0 && clock->next_step <= max_step))) {
        fmu_error(inst, function, "the serialized state holds a proposed next step of %g s (max_step = %g)",
                  clock->next_step, max_step);
        return 1;
    }
    /* 1 after initialization, 0 before it, either in the error state, which both can lead to */
    if ((clock->initialized != 0 && clock->initialized != 1) ||
        ((p & (FMU_STEP | FMU_EVENT | FMU_CONTINUOUS_TIME | FMU_TERMINATED)) && !clock->initialized) ||
        ((p & (FMU_INSTANTIATED | FMU_INITIALIZATION)) && clock->initialized)) {
        fmu_error(inst, function, "the serialized state holds initialized = %d in the instance state %s",
                  clock->initialized, phase_name(inst, p));
        return 1;
    }
    return 0;
}

/* A whole data block from outside (a deserialized state) is taken only if it holds what the layer itself
 * keeps in the instance state it names: no looser, and no stricter, so that every state the layer lets a
 * master take reads back. In every state the inputs are allowed ones (a set refuses others) and the
 * outputs the FMU calculates are finite. Before initialization ends the parameters and the start values of
 * the outputs may hold anything (they are checked when it ends); after it (also in an error state reached
 * after it), the parameters are the ones the model accepted, and every output and state is finite.
 * Returns 1, after logging why, for a block the layer never keeps. */
static int block_unreachable(fmu_instance *inst, const char *function, unsigned char *block)
{
    clock_header clock;
    fmu_solver_settings settings;
    fmu_diagnostics diagnostics;
    const fmu_variable *var;
    size_t i;
    memcpy(&clock, block, sizeof clock);
    memcpy(&settings, block + inst->section_offset[FMU_SECTION_SOLVER], sizeof settings);
    if (clock_unreachable(inst, function, &clock, settings.max_step)) return 1;
    if ((var = first_not_allowed(inst, block, is_input)) != NULL) {
        refuse_value(inst, function, var, value_in(inst, block, var));
        return 1;
    }
    if ((var = first_non_finite_output(inst, block, clock.initialized)) != NULL) {
        fmu_error(inst, function, "the serialized state holds output %s = %g; the FMU keeps its outputs finite",
                  var->name, value_in(inst, block, var));
        return 1;
    }
    for (i = 0; i < inst->n_real_inputs; i++) {
        double slope;
        memcpy(&slope, block + inst->slopes_offset + inst->real_inputs[i]->offset, sizeof slope);
        if (!isfinite(slope) || (slope != 0.0 && !inst->model->hooks->derivatives)) {
            fmu_error(inst, function, "the serialized state holds the derivative %g of input %s, which the FMU never "
                      "takes", slope, inst->real_inputs[i]->name);
            return 1;
        }
    }
    if (!clock.initialized) return 0;
    if ((i = first_non_finite_state(inst, block)) < inst->model->n_states) {
        fmu_error(inst, function, "the serialized state holds the state %s (x[%lu]) = %g; every step keeps it finite",
                  state_name(inst, i), (unsigned long)i,
                  ((const double *)(const void *)(block + inst->section_offset[FMU_SECTION_STATES]))[i]);
        return 1;
    }
    if ((var = first_not_allowed(inst, block, is_parameter)) != NULL) {
        refuse_value(inst, function, var, value_in(inst, block, var));
        return 1;
    }
    /* The derived data of an initialized state is recomputed from its parameters, not trusted: a model
     * may index with it (the number of components a generator runs). */
    if (!model_accepts_parameters(inst, block, &diagnostics)) {
        fmu_error(inst, function, "the serialized state holds parameters the model refuses: %s",
                  model_reason(&diagnostics));
        return 1;
    }
    return 0;
}

/* ---- life cycle ---- */

int fmu_instance_init(fmu_instance *inst, const fmu_host *host, const char *name, fmu_interface interface,
                      unsigned log_categories)
{
    const fmu_model *model = &fmu_model_definition;
    size_t work_doubles, name_length, i;
    inst->model = model;
    inst->host = host;
    inst->interface = interface;
    inst->log_categories = log_categories;
    layout(inst);
    name_length = strlen(name) + 1;
    work_doubles = WORK_OUTPUTS * model->n_states + 2 * (model->section_size[FMU_SECTION_OUTPUTS] / sizeof(double) + 1) +
                   model->n_states + 2 * (model->section_size[FMU_SECTION_INPUTS] / sizeof(double) + 1);
    inst->name = (char *)host->allocate(inst, name_length, 1);
    inst->block = (unsigned char *)host->allocate(inst, inst->block_size, 1);
    inst->instantiated_block = (unsigned char *)host->allocate(inst, inst->block_size, 1);
    inst->work = (double *)host->allocate(inst, work_doubles, sizeof(double));
    inst->real_outputs = (const fmu_variable **)host->allocate(inst, model->n_variables + 1, sizeof(void *));
    inst->real_inputs = (const fmu_variable **)host->allocate(inst, model->n_variables + 1, sizeof(void *));
    if (!inst->name || !inst->block || !inst->instantiated_block || !inst->work || !inst->real_outputs ||
        !inst->real_inputs)
        return -1;
    memcpy(inst->name, name, name_length);
    inst->scratch_outputs = inst->work + WORK_OUTPUTS * model->n_states; /* clear of the integrators, saved state */
    inst->scratch_derivatives = inst->scratch_outputs + model->section_size[FMU_SECTION_OUTPUTS] / sizeof(double) + 1;
    inst->scratch_inputs = inst->scratch_derivatives + model->n_states;
    inst->scratch_outputs_back = inst->scratch_inputs + 2 * (model->section_size[FMU_SECTION_INPUTS] / sizeof(double) + 1);
    for (i = 0; i < model->n_variables; i++) {
        const fmu_variable *var = &model->variables[i];
        if (var->type == FMU_REAL && var->section == FMU_SECTION_OUTPUTS)
            inst->real_outputs[inst->n_real_outputs++] = var;
        if (var->type == FMU_REAL && var->section == FMU_SECTION_INPUTS) inst->real_inputs[inst->n_real_inputs++] = var;
    }
    memset(inst->block, 0, inst->block_size);
    clock_of(inst)->phase = FMU_INSTANTIATED;
    apply_start_values(inst);
    memcpy(inst->instantiated_block, inst->block, inst->block_size);
    return 0;
}

static void free_snapshot(fmu_instance *inst, fmu_snapshot *s);

void fmu_instance_release(fmu_instance *inst)
{
    while (inst->snapshots) free_snapshot(inst, inst->snapshots);
    if (inst->name) inst->host->release(inst, inst->name);
    if (inst->block) inst->host->release(inst, inst->block);
    if (inst->instantiated_block) inst->host->release(inst, inst->instantiated_block);
    if (inst->work) inst->host->release(inst, inst->work);
    if (inst->real_outputs) inst->host->release(inst, (void *)inst->real_outputs);
    if (inst->real_inputs) inst->host->release(inst, (void *)inst->real_inputs);
}

fmu_status fmu_setup_experiment(fmu_instance *inst, const char *function, int tolerance_defined, double tolerance,
                                double start_time, int stop_time_defined, double stop_time)
{
    clock_header *clock;
    /* In Co-Simulation the accuracy is set by the parameters solver, max_step, rtol and atol; in Model
     * Exchange the tolerance is the master's solver's, which bounds the drift a step event corrects. */
    if (tolerance_defined && !(tolerance > 0.0 && isfinite(tolerance)))
        return fmu_error(inst, function, "tolerance = %g must be > 0 and finite", tolerance);
    if (!isfinite(start_time)) return fmu_error(inst, function, "startTime = %g is not finite", start_time);
    if (stop_time_defined && !(stop_time >= start_time))
        return fmu_error(inst, function, "stopTime = %g is before startTime = %g", stop_time, start_time);
    clock = clock_of(inst);
    clock->time = start_time;
    clock->last_successful_time = start_time;
    clock->stop_time_defined = stop_time_defined ? 1 : 0;
    clock->stop_time = stop_time_defined ? stop_time : 0.0;
    clock->tolerance = tolerance_defined ? tolerance : 0.0;
    return FMU_OK;
}

void fmu_enter_initialization(fmu_instance *inst) { clock_of(inst)->phase = FMU_INITIALIZATION; }

fmu_status fmu_exit_initialization(fmu_instance *inst, const char *function, int next)
{
    fmu_diagnostics diagnostics;
    const fmu_variable *var;
    size_t i;
    /* The inputs were judged where they were set. */
    if ((var = first_not_allowed(inst, inst->block, is_start_value)) != NULL)
        return refuse_value(inst, function, var, value_in(inst, inst->block, var));
    if (!model_accepts_parameters(inst, inst->block, &diagnostics))
        return fmu_error(inst, function, "%s", model_reason(&diagnostics));
    if (inst->model->hooks->seed)
        inst->model->hooks->seed(section(inst, FMU_SECTION_PARAMETERS), derived(inst),
                                 section(inst, FMU_SECTION_OUTPUTS), states(inst));
    if ((i = first_non_finite_state(inst, inst->block)) < inst->model->n_states)
        return fmu_error(inst, function, "the state %s (x[%lu]) = %g that the start values give is not finite",
                         state_name(inst, i), (unsigned long)i, states(inst)[i]);
    forget_cache(inst);
    clock_of(inst)->phase = next; /* from here on every output is computed from the state */
    if (refresh_outputs(inst, function, FMU_ERROR) != FMU_OK) return FMU_ERROR;
    clock_of(inst)->initialized = 1;
    return FMU_OK;
}

void fmu_reset(fmu_instance *inst)
{
    memcpy(inst->block, inst->instantiated_block, inst->block_size);
    forget_cache(inst);
    inst->outputs_stale = 1;
}

/* ---- getting and setting values ---- */

static fmu_status evaluate_derivatives(fmu_instance *inst, const char *function, double *dx);

/* What a read shows is up to date: before initialization ends, the outputs of the start values set so
 * far; in Model Exchange, the outputs of the states and inputs the master set since they were computed
 * (in Co-Simulation the step computes them, at its end). */
static fmu_status bring_up_to_date(fmu_instance *inst, const char *function)
{
    const int p = clock_of(inst)->phase;
    if (p == FMU_INITIALIZATION) return refresh_outputs(inst, function, recoverable(inst));
    if (inst->interface == FMU_MODEL_EXCHANGE && inst->outputs_stale &&
        (p & (FMU_EVENT | FMU_CONTINUOUS_TIME | FMU_TERMINATED)))
        return refresh_outputs(inst, function, FMU_DISCARD);
    return FMU_OK;
}

/* FMI 3.0 names its independent variable, the time, by value reference 0 (no table variable has it). */
#define TIME_VALUE_REFERENCE 0u
#define NOT_COUNTED ((size_t)-1)

/* The length of the name of the FMI 3.0 array whose first element is `var` (MA of MA[1,1]); of a scalar, its
 * whole name. */
static int array_name_length(const fmu_variable *var) { return (int)strcspn(var->name, "["); }

/* The values the variables `vr` of `type` take, checked: in FMI 2.0 (arrays = 0) a value reference names one
 * scalar; in FMI 3.0 (arrays = 1) a scalar or a whole array (by the value reference of its first element,
 * its other elements being no variables), or the time (0, when reading). NOT_COUNTED after logging why a
 * reference is refused. */
static size_t count_values(fmu_instance *inst, const char *function, fmu_type type, const unsigned vr[], size_t nvr,
                           int arrays, int reading)
{
    size_t i, total = 0;
    for (i = 0; i < nvr; i++) {
        const fmu_variable *var, *first;
        if (arrays && vr[i] == TIME_VALUE_REFERENCE && type == FMU_REAL) {
            if (!reading) {
                fmu_error(inst, function, "time (value reference 0) is the independent variable: it is not set "
                          "but moved by the master's steps and times");
                return NOT_COUNTED;
            }
            total++;
            continue;
        }
        if (!(var = lookup(inst, function, vr[i], type))) return NOT_COUNTED;
        if (arrays && var->elements == 0) {
            for (first = var; first > inst->model->variables && first->elements == 0; first--) continue;
            fmu_error(inst, function, "value reference %u is the element %s of the array %.*s, which FMI 3.0 names by "
                      "the value reference of its first element, %u", vr[i], var->name, array_name_length(first),
                      first->name, first->value_reference);
            return NOT_COUNTED;
        }
        total += arrays ? var->elements : 1;
    }
    return total;
}

/* The number of values the caller's array holds must be the number the variables take (FMI 3.0 nValues). */
static fmu_status check_value_count(fmu_instance *inst, const char *function, const unsigned vr[], size_t nvr,
                                    size_t total, size_t n_values)
{
    const fmu_variable *one = nvr == 1 ? find_variable(inst, vr[0]) : NULL;
    if (total == n_values) return FMU_OK;
    if (one)
        return fmu_error(inst, function, "nValues = %lu, but %.*s takes %lu values", (unsigned long)n_values,
                         array_name_length(one), one->name, (unsigned long)total);
    return fmu_error(inst, function, "nValues = %lu, but the %lu variables named take %lu values",
                     (unsigned long)n_values, (unsigned long)nvr, (unsigned long)total);
}

fmu_status fmu_get_values(fmu_instance *inst, const char *function, fmu_type type, const unsigned vr[], size_t nvr,
                          void *values, fmu_storage storage, int arrays, size_t n_values)
{
    size_t i, j, k, total;
    int derivatives_known = 0;
    fmu_status status;
    REQUIRE_ARRAY(vr, nvr, function);
    /* The references first: a call that names no variable of its type is an error whatever the state. */
    if ((total = count_values(inst, function, type, vr, nvr, arrays, 1)) == NOT_COUNTED) return FMU_ERROR;
    if (arrays && check_value_count(inst, function, vr, nvr, total, n_values) != FMU_OK) return FMU_ERROR;
    REQUIRE_ARRAY(values, total, function);
    if ((status = bring_up_to_date(inst, function)) != FMU_OK) return status;
    for (i = 0, k = 0; i < nvr; i++) {
        const fmu_variable *var;
        if (arrays && vr[i] == TIME_VALUE_REFERENCE && type == FMU_REAL) {
            ((double *)values)[k++] = clock_of(inst)->time;
            continue;
        }
        var = find_variable(inst, vr[i]);
        for (j = 0; j < (arrays ? var->elements : 1u); j++, k++) {
            const fmu_variable *element = var + j; /* an array's elements follow its first in the table */
            const void *p;
            if (element->section == FMU_SECTION_DERIVATIVES) {
                /* computed once for all the derivatives a call reads */
                if (!derivatives_known &&
                    (status = evaluate_derivatives(inst, function, inst->scratch_derivatives)) != FMU_OK)
                    return status;
                derivatives_known = 1;
                p = (const unsigned char *)inst->scratch_derivatives + element->offset;
            } else {
                p = location(inst, element);
            }
            if (storage == FMU_DOUBLES) {
                const double value = *(const double *)p;
                /* A step keeps what the FMU computes finite, but before initialization a state holds the start
                 * value as set, judged only at ExitInitializationMode, and a restored FMU state taken then holds
                 * it too: such a value is not handed out as a result. */
                if (!isfinite(value) && (element->causality == FMU_OUTPUT || element->causality == FMU_LOCAL))
                    return fmu_error(inst, function, "%s %s = %g is not finite (a start value not yet judged, "
                                     "or a restored FMU state that holds one)", causality_name(element->causality),
                                     element->name, value);
                ((double *)values)[k] = value;
            } else if (storage == FMU_INTS) ((int *)values)[k] = *(const int *)p;
            else ((unsigned char *)values)[k] = (unsigned char)(*(const int *)p != 0);
        }
    }
    return FMU_OK;
}

static int given_int(const void *values, fmu_storage storage, size_t i)
{
    return storage == FMU_INTS ? ((const int *)values)[i] : (int)((const unsigned char *)values)[i];
}

/* Whether `value`, the k-th of a set, may be given to `element` in phase p; if not, logs why. */
static fmu_status judge_value(fmu_instance *inst, const char *function, const fmu_variable *element, fmu_type type,
                              const void *values, fmu_storage storage, size_t k, int p)
{
    if (!settable(element, p))
        return fmu_error(inst, function, "%s %s %s cannot be set in state %s", variability_name(element->variability),
                         causality_name(element->causality), element->name, phase_name(inst, p));
    if (type == FMU_BOOLEAN) {
        const int b = given_int(values, storage, k);
        if (b != 0 && b != 1)
            return fmu_error(inst, function, "%s = %d is not %s", element->name, b, inst->host->boolean_values);
    }
    /* An input is used as it is by the next step: it is judged where it enters. So is a state that Model
     * Exchange sets in Continuous-Time Mode, as fmu_set_continuous_states judges it. */
    if (element->causality == FMU_INPUT) {
        const double value = type == FMU_REAL ? ((const double *)values)[k] : (double)given_int(values, storage, k);
        if (!value_allowed(element, value)) return refuse_value(inst, function, element, value);
    } else if (p == FMU_CONTINUOUS_TIME && !isfinite(((const double *)values)[k])) {
        return fmu_error(inst, function, "the state %s = %g is not finite", element->name, ((const double *)values)[k]);
    }
    return FMU_OK;
}

fmu_status fmu_set_values(fmu_instance *inst, const char *function, fmu_type type, const unsigned vr[], size_t nvr,
                          const void *values, fmu_storage storage, int arrays, size_t n_values)
{
    size_t i, j, k, total;
    const int p = clock_of(inst)->phase;
    REQUIRE_ARRAY(vr, nvr, function);
    if ((total = count_values(inst, function, type, vr, nvr, arrays, 0)) == NOT_COUNTED) return FMU_ERROR;
    if (arrays && check_value_count(inst, function, vr, nvr, total, n_values) != FMU_OK) return FMU_ERROR;
    REQUIRE_ARRAY(values, total, function);
    /* Every value is judged before any is taken, so a refused call changes nothing. */
    for (i = 0, k = 0; i < nvr; i++) {
        const fmu_variable *var = find_variable(inst, vr[i]);
        for (j = 0; j < (arrays ? var->elements : 1u); j++, k++)
            if (judge_value(inst, function, var + j, type, values, storage, k, p) != FMU_OK) return FMU_ERROR;
    }
    for (i = 0, k = 0; i < nvr; i++) {
        const fmu_variable *var = find_variable(inst, vr[i]);
        for (j = 0; j < (arrays ? var->elements : 1u); j++, k++) {
            if (type == FMU_REAL) *(double *)location(inst, var + j) = ((const double *)values)[k];
            else *(int *)location(inst, var + j) = given_int(values, storage, k);
        }
    }
    if (nvr > 0) inst->outputs_stale = 1;
    return FMU_OK;
}

/* ---- FMU state: a copy of the data block ---- */

struct fmu_snapshot {
    fmu_snapshot *previous, *next; /* the instance's live snapshots, freed with it */
    double block[];                /* block_size bytes, double-aligned */
};

/* An FMU state belongs to the instance that made it (FMI 2.0 section 2.1.8). It is looked up among this
 * instance's own, by address alone: a state of another instance, freed or not, is never read. */
static fmu_snapshot *as_snapshot(fmu_instance *inst, const char *function, void *state)
{
    fmu_snapshot *s;
    if (!state) {
        fmu_error(inst, function, "FMUstate is NULL");
        return NULL;
    }
    for (s = inst->snapshots; s; s = s->next)
        if ((void *)s == state) return s;
    fmu_error(inst, function, "FMUstate was not made by instance %s: an FMU state belongs to the instance that made it",
              inst->name);
    return NULL;
}

static fmu_snapshot *new_snapshot(fmu_instance *inst)
{
    fmu_snapshot *s = (fmu_snapshot *)inst->host->allocate(inst, 1, sizeof(fmu_snapshot) + inst->block_size);
    if (!s) return NULL;
    s->previous = NULL;
    s->next = inst->snapshots;
    if (inst->snapshots) inst->snapshots->previous = s;
    inst->snapshots = s;
    return s;
}

static void free_snapshot(fmu_instance *inst, fmu_snapshot *s)
{
    if (s->previous) s->previous->next = s->next;
    else inst->snapshots = s->next;
    if (s->next) s->next->previous = s->previous;
    inst->host->release(inst, s);
}

fmu_status fmu_get_state(fmu_instance *inst, const char *function, void **state)
{
    fmu_snapshot *s;
    if (!state) return fmu_error(inst, function, "argument FMUstate is NULL");
    if (*state) {
        if (!(s = as_snapshot(inst, function, *state))) return FMU_ERROR;
    } else if (!(s = new_snapshot(inst))) {
        return fmu_error(inst, function, "out of memory for an FMU state of %lu bytes",
                         (unsigned long)inst->block_size);
    }
    memcpy(s->block, inst->block, inst->block_size);
    *state = s;
    return FMU_OK;
}

fmu_status fmu_set_state(fmu_instance *inst, const char *function, void *state)
{
    fmu_snapshot *s;
    if (!(s = as_snapshot(inst, function, state))) return FMU_ERROR;
    memcpy(inst->block, s->block, inst->block_size);
    forget_cache(inst);
    inst->outputs_stale = 1;
    return FMU_OK;
}

fmu_status fmu_free_state(fmu_instance *inst, const char *function, void **state)
{
    fmu_snapshot *s;
    if (!state) return fmu_error(inst, function, "argument FMUstate is NULL");
    if (!*state) return FMU_OK;
    if (!(s = as_snapshot(inst, function, *state))) return FMU_ERROR;
    free_snapshot(inst, s);
    *state = NULL;
    return FMU_OK;
}

/* Serialized form, all integers in the writer's byte order (checked by the byte-order mark):
 *   magic[16] | format version u32 | byte-order mark u32 | token[64] | block size u64 | block | FNV-1a u64
 * The block holds no pointer, so it means the same in any process running this FMU's binary. */
#define SERIAL_MAGIC "vesselfmu-state"
#define SERIAL_VERSION 3u /* 2: the clock says whether initialization has ended; 3: the master's tolerance, the
                           * inputs' derivatives */
#define SERIAL_BYTE_ORDER 0x01020304u
#define SERIAL_TOKEN_SIZE 64u
#define SERIAL_HEADER_SIZE (16u + 4u + 4u + SERIAL_TOKEN_SIZE + 8u)

static unsigned long long fnv1a(const unsigned char *data, size_t size)
{
    unsigned long long h = 14695981039346656037ull;
    size_t i;
    for (i = 0; i < size; i++) {
        h ^= data[i];
        h *= 1099511628211ull;
    }
    return h;
}

static size_t serialized_size(const fmu_instance *inst) { return SERIAL_HEADER_SIZE + inst->block_size + 8u; }

static void write_header(const fmu_instance *inst, unsigned char *out)
{
    char magic[16] = {0};
    char token[SERIAL_TOKEN_SIZE] = {0};
    unsigned version = SERIAL_VERSION, order = SERIAL_BYTE_ORDER;
    unsigned long long size = inst->block_size;
    size_t token_length = strlen(inst->model->instantiation_token);
    memcpy(magic, SERIAL_MAGIC, sizeof SERIAL_MAGIC < sizeof magic ? sizeof SERIAL_MAGIC : sizeof magic);
    memcpy(token, inst->model->instantiation_token, token_length < sizeof token ? token_length : sizeof token);
    memcpy(out, magic, 16);
    memcpy(out + 16, &version, 4);
    memcpy(out + 20, &order, 4);
    memcpy(out + 24, token, SERIAL_TOKEN_SIZE);
    memcpy(out + 24 + SERIAL_TOKEN_SIZE, &size, 8);
}

fmu_status fmu_serialized_size(fmu_instance *inst, const char *function, void *state, size_t *size)
{
    if (!as_snapshot(inst, function, state)) return FMU_ERROR;
    if (!size) return fmu_error(inst, function, "argument size is NULL");
    *size = serialized_size(inst);
    return FMU_OK;
}

fmu_status fmu_serialize(fmu_instance *inst, const char *function, void *state, unsigned char *bytes, size_t size)
{
    fmu_snapshot *s;
    unsigned long long checksum;
    if (!(s = as_snapshot(inst, function, state))) return FMU_ERROR;
    if (!bytes) return fmu_error(inst, function, "argument serializedState is NULL");
    if (size < serialized_size(inst))
        return fmu_error(inst, function, "size = %lu, but the serialized state takes %lu bytes", (unsigned long)size,
                         (unsigned long)serialized_size(inst));
    write_header(inst, bytes);
    memcpy(bytes + SERIAL_HEADER_SIZE, s->block, inst->block_size);
    checksum = fnv1a(bytes, SERIAL_HEADER_SIZE + inst->block_size);
    memcpy(bytes + SERIAL_HEADER_SIZE + inst->block_size, &checksum, 8);
    return FMU_OK;
}

fmu_status fmu_deserialize(fmu_instance *inst, const char *function, const unsigned char *bytes, size_t size,
                           void **state)
{
    unsigned char expected[SERIAL_HEADER_SIZE];
    unsigned long long checksum;
    fmu_snapshot *s;
    if (!bytes || !state) return fmu_error(inst, function, "argument serializedState or FMUstate is NULL");
    if (size != serialized_size(inst))
        return fmu_error(inst, function, "a serialized state of this FMU has %lu bytes, got %lu",
                         (unsigned long)serialized_size(inst), (unsigned long)size);
    write_header(inst, expected);
    if (memcmp(bytes, expected, 16) != 0) return fmu_error(inst, function, "the bytes are not a vesselfmu FMU state");
    if (memcmp(bytes + 16, expected + 16, 8) != 0)
        return fmu_error(inst, function, "the state was written by another format version or byte order");
    if (memcmp(bytes + 24, expected + 24, SERIAL_TOKEN_SIZE + 8) != 0)
        return fmu_error(inst, function, "the state belongs to another FMU (guid or layout differs)");
    memcpy(&checksum, bytes + SERIAL_HEADER_SIZE + inst->block_size, 8);
    if (checksum != fnv1a(bytes, SERIAL_HEADER_SIZE + inst->block_size))
        return fmu_error(inst, function, "checksum mismatch: the serialized state is corrupted");
    /* The state is an output only (FMI 2.0 section 2.1.8): a new state, whatever it held. */
    if (!(s = new_snapshot(inst))) return fmu_error(inst, function, "out of memory for an FMU state");
    memcpy(s->block, bytes + SERIAL_HEADER_SIZE, inst->block_size);
    /* The checksum detects damage, not intent: the contents must also make sense. */
    if (block_unreachable(inst, function, (unsigned char *)s->block)) {
        free_snapshot(inst, s);
        return FMU_ERROR;
    }
    *state = s;
    return FMU_OK;
}

/* ---- stepping ---- */

typedef struct {
    fmu_instance *inst;
    fmu_diagnostics *diagnostics;
    double t0;       /* the start of the step */
    int interpolate; /* some input has a derivative over this step */
} rhs_context;

static double *slopes(const fmu_instance *inst) { return (double *)(void *)(inst->block + inst->slopes_offset); }

static double slope_of(const fmu_instance *inst, const fmu_variable *var)
{
    return *(const double *)(const void *)((const unsigned char *)slopes(inst) + var->offset);
}

static int any_slope(const fmu_instance *inst)
{
    size_t i;
    for (i = 0; i < inst->n_real_inputs; i++)
        if (slope_of(inst, inst->real_inputs[i]) != 0.0) return 1;
    return 0;
}

/* The inputs at time t of the step: each Real input on the line of its value and derivative, inside its
 * bounds; the inputs as held when no input has a derivative, so that a step without them computes as the
 * layer always did, bit for bit. */
static const void *inputs_at(const rhs_context *ctx, double t)
{
    const fmu_instance *inst = ctx->inst;
    const unsigned char *held = (const unsigned char *)section(inst, FMU_SECTION_INPUTS);
    unsigned char *now = (unsigned char *)inst->scratch_inputs;
    size_t i;
    if (!ctx->interpolate) return held;
    memcpy(now, held, inst->model->section_size[FMU_SECTION_INPUTS]);
    for (i = 0; i < inst->n_real_inputs; i++) {
        const fmu_variable *var = inst->real_inputs[i];
        const double slope = slope_of(inst, var);
        if (slope != 0.0) {
            const double u = *(const double *)(const void *)(held + var->offset) + slope * (t - ctx->t0);
            *(double *)(void *)(now + var->offset) = u < var->min ? var->min : u > var->max ? var->max : u;
        }
    }
    return now;
}

static int model_rhs(void *context, double t, const double *x, double *x_dot)
{
    rhs_context *ctx = (rhs_context *)context;
    const fmu_instance *inst = ctx->inst;
    return inst->model->hooks->derivatives(section(inst, FMU_SECTION_PARAMETERS), derived(inst), inputs_at(ctx, t),
                                           x, x_dot, ctx->diagnostics);
}

static void model_post_step(void *context, double t, double *x)
{
    rhs_context *ctx = (rhs_context *)context;
    const fmu_instance *inst = ctx->inst;
    if (inst->model->hooks->project)
        inst->model->hooks->project(section(inst, FMU_SECTION_PARAMETERS), derived(inst), inputs_at(ctx, t), x);
}

static int all_finite(const double *x, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

/* The most internal steps one communication step takes (RK4 substeps, or Dormand-Prince attempts, accepted
 * or rejected), so that no setting and no parameter makes a step run for long: a step that would need more
 * fails, naming the settings. 1e5 steps of the costliest model, Vessel6DOF, take 0.07 s (RK4) and 0.14 s
 * (Dormand-Prince) of a 2-core CI runner, and under half a second in its sanitizer build; a communication
 * step of 1000 s still fits at the default max_step of 0.01 s. */
#define MAX_STEPS_PER_DO_STEP 100000L

/* The states a step can change: all of them, or those the parameters bring to life. */
static size_t live_states(const fmu_instance *inst)
{
    const fmu_model *m = inst->model;
    const size_t n = m->hooks->live_states ? m->hooks->live_states(section(inst, FMU_SECTION_PARAMETERS), derived(inst))
                                           : m->n_states;
    return n < m->n_states ? n : m->n_states;
}

/* One communication step of the state, by the model's exact flow or by the solver the parameter
 * `solver` chose; ends exactly at t + h. Returns 0, or 1 after logging why (the caller restores the
 * state). Every way of failing is judged once, after the branches: a model that logged its own
 * reason, a non-zero status (a derivatives function may fail without saying why), or a state that
 * is no longer finite. */
static int integrate(fmu_instance *inst, rhs_context *ctx, const char *function, double t, double h)
{
    const fmu_solver_settings *settings = solver(inst);
    double *x = states(inst), *work = inst->work;
    double proposal = 0.0;
    /* Neither solver steps further than max_step. */
    const double needed = inst->model->hooks->advance ? 1.0 : ceil(h / settings->max_step * (1.0 - 1e-12));
    int status;
    if (!(needed <= (double)MAX_STEPS_PER_DO_STEP)) {
        fmu_error(inst, function, "communicationStepSize = %g needs %g internal steps of at most max_step = %g, more "
                  "than the %ld one step may take: take shorter communication steps, or a longer max_step", h,
                  needed, settings->max_step, MAX_STEPS_PER_DO_STEP);
        return 1;
    }
    if (inst->model->hooks->advance) {
        status = inst->model->hooks->advance(section(inst, FMU_SECTION_PARAMETERS), derived(inst),
                                             section(inst, FMU_SECTION_INPUTS), x, h, work, ctx->diagnostics);
    } else if (settings->solver == FMU_SOLVER_DOPRI5) {
        proposal = clock_of(inst)->next_step;
        status = dopri5_integrate(model_rhs, model_post_step, ctx, inst->model->n_states, t, t + h, x, &proposal,
                                  settings->max_step, settings->rtol, settings->atol, MAX_STEPS_PER_DO_STEP, work);
    } else {
        /* Equal substeps no longer than max_step, so that the step ends exactly at t + h. */
        const size_t n = needed < 1.0 ? 1u : (size_t)needed;
        const double dt = h / (double)n;
        size_t k;
        for (k = 0, status = 0; k < n && status == 0 && !ctx->diagnostics->failed; k++) {
            status = rk4_step(model_rhs, ctx, inst->model->n_states, t + (double)k * dt, dt, x, work);
            if (status == 0) model_post_step(ctx, k + 1 == n ? t + h : t + (double)(k + 1) * dt, x);
            if (status == 0 && !all_finite(x, inst->model->n_states)) status = 1;
        }
    }
    if (ctx->diagnostics->failed) {
        fmu_error(inst, function, "%s", ctx->diagnostics->message);
        return 1;
    }
    if (status == DOPRI5_TOO_MANY_STEPS) {
        fmu_error(inst, function, "the adaptive solver needed more than %ld steps between t = %.17g and %.17g to keep "
                  "the error below rtol = %g, atol = %g (max_step = %g): loosen rtol or atol, or take shorter "
                  "communication steps (the model may be stiff with these parameters); the step is not taken",
                  MAX_STEPS_PER_DO_STEP, t, t + h, settings->rtol, settings->atol, settings->max_step);
        return 1;
    }
    if (status == DOPRI5_STEP_TOO_SMALL) {
        fmu_error(inst, function, "the adaptive solver could not keep the error below rtol = %g, atol = %g between "
                  "t = %.17g and %.17g (the step size fell below rounding); the step is not taken", settings->rtol,
                  settings->atol, t, t + h);
        return 1;
    }
    if (status != 0 || !all_finite(x, live_states(inst))) {
        fmu_error(inst, function, "the state became non-finite between t = %.17g and %.17g; the step is not taken",
                  t, t + h);
        return 1;
    }
    if (!inst->model->hooks->advance && settings->solver == FMU_SOLVER_DOPRI5) clock_of(inst)->next_step = proposal;
    return 0;
}

fmu_status fmu_do_step(fmu_instance *inst, const char *function, double t, double h)
{
    clock_header *clock = clock_of(inst);
    const fmu_model *m = inst->model;
    double *x, *x_saved, end_time;
    size_t n_live;
    fmu_diagnostics diagnostics;
    rhs_context ctx;

    if (!(h > 0.0) || !isfinite(h))
        return fmu_error(inst, function, "communicationStepSize = %g must be > 0 and finite", h);
    if (!isfinite(t) || !same_time(t, clock->time))
        return fmu_error(inst, function, "currentCommunicationPoint = %.17g is not the FMU's time %.17g", t,
                         clock->time);
    end_time = t + h;
    /* Far from t = 0 a short step rounds away: the state would move while the time stood still. */
    if (!(end_time > t))
        return fmu_error(inst, function, "communicationStepSize = %g does not advance the time from t = %.17g: t + h "
                         "rounds to t", h, t);
    if (clock->stop_time_defined && end_time > clock->stop_time && !same_time(end_time, clock->stop_time))
        return fmu_error(inst, function, "the step to t = %.17g passes stopTime = %.17g", end_time, clock->stop_time);

    x = states(inst);
    x_saved = inst->work + WORK_SAVED * m->n_states;
    n_live = live_states(inst);
    memcpy(x_saved, x, n_live * sizeof(double));
    clear(&diagnostics);
    ctx.inst = inst;
    ctx.diagnostics = &diagnostics;
    ctx.t0 = t;
    ctx.interpolate = any_slope(inst);
    if (integrate(inst, &ctx, function, t, h)) {
        memcpy(x, x_saved, n_live * sizeof(double));
        return FMU_ERROR;
    }
    if (ctx.interpolate) {
        /* The inputs end where their lines reached, the derivatives are spent; both as before on failure. */
        const size_t size = m->section_size[FMU_SECTION_INPUTS];
        unsigned char *held = (unsigned char *)section(inst, FMU_SECTION_INPUTS);
        unsigned char *kept = (unsigned char *)inst->scratch_inputs + size + sizeof(double);
        const void *at_end = inputs_at(&ctx, end_time);
        memcpy(kept, held, size);
        memcpy(held, at_end, size);
        if (refresh_outputs(inst, function, FMU_ERROR) != FMU_OK) {
            memcpy(held, kept, size);
            memcpy(x, x_saved, n_live * sizeof(double));
            return FMU_ERROR;
        }
        memset(slopes(inst), 0, size);
    } else if (refresh_outputs(inst, function, FMU_ERROR) != FMU_OK) {
        memcpy(x, x_saved, n_live * sizeof(double));
        return FMU_ERROR;
    }
    clock->time = end_time;
    clock->last_successful_time = end_time;
    if (clock->stop_time_defined && (end_time >= clock->stop_time || same_time(end_time, clock->stop_time)))
        clock->terminated = 1;
    return FMU_OK;
}

/* ---- Model Exchange: the master's solver integrates the state ---- */

size_t fmu_n_continuous_states(const fmu_instance *inst)
{
    return inst->model->hooks->derivatives ? inst->model->n_states : 0;
}

static fmu_status check_length(fmu_instance *inst, const char *function, size_t given, size_t expected,
                               const char *what)
{
    if (given != expected)
        return fmu_error(inst, function, "the array has %lu elements, but %s has %lu %s", (unsigned long)given,
                         inst->model->model_identifier, (unsigned long)expected, what);
    return FMU_OK;
}

/* The derivatives at the current state and inputs, into dx (n_states doubles), with no side effect on
 * the instance: what the master's solver integrates. Before initialization ends they follow from the
 * start values set so far, once those are valid. */
static fmu_status evaluate_derivatives(fmu_instance *inst, const char *function, double *dx)
{
    const fmu_model *m = inst->model;
    fmu_diagnostics diagnostics;
    size_t i;
    int status;
    if (!m->hooks->derivatives)
        return fmu_error(inst, function, "%s moves by its exact flow: its state has no derivatives",
                         m->model_identifier);
    if (!clock_of(inst)->initialized) {
        char why[900];
        if (invalid_start_values(inst, why, sizeof why))
            return fail_as(inst, recoverable(inst), function, "the derivatives need valid start values: %s", why);
    }
    clear(&diagnostics);
    status = m->hooks->derivatives(section(inst, FMU_SECTION_PARAMETERS), derived(inst),
                                   section(inst, FMU_SECTION_INPUTS), states(inst), dx, &diagnostics);
    if (diagnostics.failed) return fail_as(inst, recoverable(inst), function, "%s", diagnostics.message);
    if (status != 0)
        return fail_as(inst, recoverable(inst), function, "the model could not compute its derivatives at this state");
    for (i = 0; i < m->n_states; i++)
        if (!isfinite(dx[i]))
            return fail_as(inst, recoverable(inst), function, "the derivative of %s (x[%lu]) = %g is not finite at "
                           "this state", state_name(inst, i), (unsigned long)i, dx[i]);
    return FMU_OK;
}

/* Any finite time, also past the stop time: a master's solver may evaluate the derivatives beyond it to
 * interpolate its output there (CVODE does), and no model's equations depend on the time. */
fmu_status fmu_set_time(fmu_instance *inst, const char *function, double time)
{
    clock_header *clock = clock_of(inst);
    if (!isfinite(time)) return fmu_error(inst, function, "time = %g is not finite", time);
    clock->time = time;
    clock->last_successful_time = time;
    return FMU_OK;
}

fmu_status fmu_set_continuous_states(fmu_instance *inst, const char *function, const double x[], size_t nx)
{
    size_t i;
    REQUIRE_ARRAY(x, nx, function);
    if (check_length(inst, function, nx, fmu_n_continuous_states(inst), "continuous states") != FMU_OK)
        return FMU_ERROR;
    for (i = 0; i < nx; i++)
        if (!isfinite(x[i]))
            return fmu_error(inst, function, "the state %s (x[%lu]) = %g is not finite", state_name(inst, i),
                             (unsigned long)i, x[i]);
    memcpy(states(inst), x, nx * sizeof(double));
    inst->outputs_stale = 1;
    return FMU_OK;
}

fmu_status fmu_get_continuous_states(fmu_instance *inst, const char *function, double x[], size_t nx)
{
    REQUIRE_ARRAY(x, nx, function);
    if (check_length(inst, function, nx, fmu_n_continuous_states(inst), "continuous states") != FMU_OK)
        return FMU_ERROR;
    if (!clock_of(inst)->initialized) {
        char unreported[900]; /* the states as the start values set so far give them, once they are valid */
        (void)invalid_start_values(inst, unreported, sizeof unreported);
    }
    memcpy(x, states(inst), nx * sizeof(double));
    return FMU_OK;
}

fmu_status fmu_get_nominals(fmu_instance *inst, const char *function, double nominals[], size_t nx)
{
    size_t i;
    REQUIRE_ARRAY(nominals, nx, function);
    if (check_length(inst, function, nx, fmu_n_continuous_states(inst), "continuous states") != FMU_OK)
        return FMU_ERROR;
    for (i = 0; i < nx; i++) nominals[i] = 1.0; /* no better knowledge of their scale (FMI 2.0 section 3.2.2) */
    return FMU_OK;
}

fmu_status fmu_get_derivatives(fmu_instance *inst, const char *function, double dx[], size_t nx)
{
    fmu_status status;
    REQUIRE_ARRAY(dx, nx, function);
    if (check_length(inst, function, nx, fmu_n_continuous_states(inst), "continuous states") != FMU_OK)
        return FMU_ERROR;
    /* into scratch first: a state the model cannot handle leaves the caller's array as it was */
    if ((status = evaluate_derivatives(inst, function, inst->scratch_derivatives)) != FMU_OK) return status;
    memcpy(dx, inst->scratch_derivatives, nx * sizeof(double));
    return FMU_OK;
}

fmu_status fmu_get_event_indicators(fmu_instance *inst, const char *function, double z[], size_t ni)
{
    (void)z;
    return check_length(inst, function, ni, 0, "event indicators");
}

/* The relative drift a step event lets the state take before the projection corrects it: the tolerance
 * of the master's solver, where it gave one, else the parameter rtol. */
static double drift_tolerance(const fmu_instance *inst)
{
    const double t = clock_of(inst)->tolerance;
    return t > 0.0 ? t : solver(inst)->rtol;
}

/* Whether some state of `after` differs from `before` by more than the drift tolerance (nominals 1). */
static int moved_beyond_tolerance(const fmu_instance *inst, const double *before, const double *after)
{
    const double tolerance = drift_tolerance(inst);
    size_t i;
    for (i = 0; i < inst->model->n_states; i++)
        if (fabs(after[i] - before[i]) > tolerance * fmax(1.0, fabs(before[i]))) return 1;
    return 0;
}

static void apply_projection(const fmu_instance *inst, double *x)
{
    inst->model->hooks->project(section(inst, FMU_SECTION_PARAMETERS), derived(inst),
                                section(inst, FMU_SECTION_INPUTS), x);
}

fmu_status fmu_completed_integrator_step(fmu_instance *inst, const char *function, int *enter_event_mode)
{
    double *projected = inst->work; /* the solvers' scratch, unused in Model Exchange */
    const size_t n = inst->model->n_states;
    if (!enter_event_mode) return fmu_error(inst, function, "argument enterEventMode is NULL");
    *enter_event_mode = 0;
    if (!inst->model->hooks->project) return FMU_OK;
    memcpy(projected, states(inst), n * sizeof(double));
    apply_projection(inst, projected);
    *enter_event_mode = moved_beyond_tolerance(inst, states(inst), projected);
    return FMU_OK;
}

fmu_status fmu_update_discrete_states(fmu_instance *inst, const char *function, int *values_changed,
                                      int *more_needed)
{
    double *x = states(inst), *before = inst->work;
    const size_t n = inst->model->n_states;
    size_t i;
    if (!values_changed || !more_needed) return fmu_error(inst, function, "argument eventInfo is NULL");
    *values_changed = 0;
    *more_needed = 0;
    if (!inst->model->hooks->project) return FMU_OK;
    memcpy(before, x, n * sizeof(double));
    apply_projection(inst, x);
    if (!all_finite(x, n)) {
        memcpy(x, before, n * sizeof(double));
        return fmu_error(inst, function, "the model's projection made the state non-finite; the state is kept");
    }
    for (i = 0; i < n && !*values_changed; i++) *values_changed = x[i] != before[i];
    /* A second projection of a state it moved beyond the tolerance may move it further (a guidance passing
     * two waypoints at once); one it moved by rounding only is where it belongs. */
    *more_needed = moved_beyond_tolerance(inst, before, x);
    if (*values_changed) inst->outputs_stale = 1;
    return FMU_OK;
}


/* What both calls of input and output derivatives need: a model a solver integrates (a generator moves by
 * its exact flow under inputs held over a step, as its `capability` flag says), and the arrays nvr counts. */
static fmu_status derivative_arguments(fmu_instance *inst, const char *function, const char *capability,
                                       const unsigned vr[], size_t nvr, const int order[], const double values[])
{
    if (!inst->model->hooks->derivatives)
        return fmu_error(inst, function, "not supported: %s moves by its exact flow under inputs held over a step "
                         "(%s)", inst->model->model_identifier, capability);
    REQUIRE_ARRAY(vr, nvr, function);
    REQUIRE_ARRAY(order, nvr, function);
    REQUIRE_ARRAY(values, nvr, function);
    return FMU_OK;
}

fmu_status fmu_set_input_derivatives(fmu_instance *inst, const char *function, const unsigned vr[], size_t nvr,
                                     const int order[], const double values[])
{
    size_t i;
    if (derivative_arguments(inst, function, "canInterpolateInputs=\"false\"", vr, nvr, order, values) != FMU_OK)
        return FMU_ERROR;
    /* All are checked before any is taken, so that a refused call changes nothing. */
    for (i = 0; i < nvr; i++) {
        const fmu_variable *var = lookup(inst, function, vr[i], FMU_REAL);
        if (!var) return FMU_ERROR;
        if (var->causality != FMU_INPUT)
            return fmu_error(inst, function, "%s %s is not an input: only inputs have derivatives to set",
                             causality_name(var->causality), var->name);
        if (order[i] != 1)
            return fmu_error(inst, function, "order %d of the derivative of input %s: the FMU holds its inputs to "
                             "first order, so only order 1 is taken", order[i], var->name);
        if (!isfinite(values[i]))
            return fmu_error(inst, function, "the derivative of input %s = %g is not finite", var->name, values[i]);
    }
    for (i = 0; i < nvr; i++) {
        const fmu_variable *var = find_variable(inst, vr[i]);
        *(double *)(void *)((unsigned char *)slopes(inst) + var->offset) = values[i];
    }
    return FMU_OK;
}

/* The time step of the central difference along the motion: the longest in which no state and no input moves
 * by more than the cube root of the double precision relative to its size (which balances the difference's
 * truncation and rounding errors); 0 when nothing moves. */
static double motion_step(const fmu_instance *inst, const double *dx)
{
    const double *x = states(inst);
    const unsigned char *u = (const unsigned char *)section(inst, FMU_SECTION_INPUTS);
    double longest = HUGE_VAL;
    size_t i;
    for (i = 0; i < inst->model->n_states; i++)
        if (dx[i] != 0.0) longest = fmin(longest, (1.0 + fabs(x[i])) / fabs(dx[i]));
    for (i = 0; i < inst->n_real_inputs; i++) {
        const size_t at = inst->real_inputs[i]->offset;
        const double slope = *(const double *)(const void *)((const unsigned char *)slopes(inst) + at);
        if (slope != 0.0) longest = fmin(longest, (1.0 + fabs(*(const double *)(const void *)(u + at))) / fabs(slope));
    }
    return longest == HUGE_VAL ? 0.0 : cbrt(DBL_EPSILON) * longest;
}

/* The outputs at the state and the inputs moved by `h` seconds along their derivatives, into `out`. The
 * integrators' vectors and the input scratch are free outside a step (a model with an exact flow, whose
 * advance may keep a cache there, has no output derivatives). */
static void outputs_moved(fmu_instance *inst, const double *dx, double h, void *out)
{
    const fmu_model *m = inst->model;
    const double *x = states(inst);
    double *x_moved = inst->work;
    unsigned char *u_moved = (unsigned char *)inst->scratch_inputs;
    size_t i;
    for (i = 0; i < m->n_states; i++) x_moved[i] = x[i] + h * dx[i];
    memcpy(u_moved, section(inst, FMU_SECTION_INPUTS), m->section_size[FMU_SECTION_INPUTS]);
    for (i = 0; i < inst->n_real_inputs; i++) {
        const size_t at = inst->real_inputs[i]->offset;
        *(double *)(void *)(u_moved + at) += h * *(const double *)(const void *)((const unsigned char *)slopes(inst) + at);
    }
    m->hooks->outputs(section(inst, FMU_SECTION_PARAMETERS), derived(inst), (const void *)u_moved, x_moved, out);
}

/* maxOutputDerivativeOrder="1" holds for every Real output: an output that is a state gives its derivative
 * from the model's equations; any other continuous one the rate at which the outputs function changes along
 * the motion (the state's derivatives and the inputs' slopes), by a central difference; a discrete one 0. */
fmu_status fmu_get_output_derivatives(fmu_instance *inst, const char *function, const unsigned vr[], size_t nvr,
                                      const int order[], double values[])
{
    size_t i;
    fmu_status status;
    double h = 0.0;
    int moved = 0;
    if (derivative_arguments(inst, function, "maxOutputDerivativeOrder=\"0\"", vr, nvr, order, values) != FMU_OK)
        return FMU_ERROR;
    for (i = 0; i < nvr; i++) {
        const fmu_variable *var = lookup(inst, function, vr[i], FMU_REAL);
        if (!var) return FMU_ERROR;
        if (var->causality != FMU_OUTPUT)
            return fmu_error(inst, function, "%s %s is not an output: only outputs have derivatives to get",
                             causality_name(var->causality), var->name);
        if (order[i] != 1)
            return fmu_error(inst, function, "order %d of the derivative of output %s: only order 1 is given "
                             "(maxOutputDerivativeOrder=\"1\")", order[i], var->name);
    }
    if (nvr == 0) return FMU_OK;
    if ((status = evaluate_derivatives(inst, function, inst->scratch_derivatives)) != FMU_OK) return status;
    for (i = 0; i < nvr; i++) {
        const fmu_variable *var = find_variable(inst, vr[i]);
        if (var->section == FMU_SECTION_STATES) {
            values[i] = inst->scratch_derivatives[var->offset / sizeof(double)];
        } else if (var->variability != FMU_CONTINUOUS || !inst->model->hooks->outputs) {
            values[i] = 0.0;
        } else {
            if (!moved) {
                h = motion_step(inst, inst->scratch_derivatives);
                if (h > 0.0) {
                    outputs_moved(inst, inst->scratch_derivatives, h, inst->scratch_outputs);
                    outputs_moved(inst, inst->scratch_derivatives, -h, inst->scratch_outputs_back);
                }
                moved = 1;
            }
            values[i] = h > 0.0 ? (*(const double *)(const void *)((const unsigned char *)inst->scratch_outputs +
                                                                    var->offset) -
                                   *(const double *)(const void *)((const unsigned char *)inst->scratch_outputs_back +
                                                                    var->offset)) / (2.0 * h)
                                : 0.0;
            if (!isfinite(values[i]))
                return fail_as(inst, recoverable(inst), function, "the derivative of output %s = %g is not finite at "
                               "this state", var->name, values[i]);
        }
    }
    return FMU_OK;
}

double fmu_last_successful_time(const fmu_instance *inst) { return clock_of(inst)->last_successful_time; }
int fmu_reached_stop_time(const fmu_instance *inst) { return clock_of(inst)->terminated; }

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif
