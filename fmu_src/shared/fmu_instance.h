/* The version-independent core of the FMI layer: one instance of one model, in the core's own terms.
 *
 * An API shim per standard (fmi2/fmi2_functions.c, fmi3/fmi3_functions.c) exports that standard's functions
 * and calls these, converting its types and statuses and naming its own functions in every message; the
 * core holds everything an instance is and does: the data block, the clock, the value table lookups, the
 * rules of when a variable may be set, the validation of values and states, the outputs, the integrators,
 * the FMU states and their serialization, logging. Neither the core nor a shim knows a model: a model is
 * reached through fmu_model.h only.
 *
 * The shim's instance is a struct whose first member is an fmu_instance, so that the core hands the shim's
 * callbacks (memory, logging) the instance they belong to. Every function below that can fail takes the
 * name of the FMI function it serves, logs "function: message" through the shim's log callback and returns
 * FMU_ERROR, leaving the instance in the error state (FMU_ERROR_STATE); a refused call changes nothing else. */
#ifndef FMU_INSTANCE_H
#define FMU_INSTANCE_H

#include <stddef.h>

#include "fmu_model.h"

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

typedef enum { FMU_OK, FMU_WARNING, FMU_DISCARD, FMU_ERROR } fmu_status;

/* The instance states of the FMI state machines, as bits so that a function can name the set it is
 * allowed in. Co-Simulation knows FMU_STEP (FMI 2.0 stepComplete, FMI 3.0 Step Mode), Model Exchange
 * FMU_EVENT and FMU_CONTINUOUS_TIME; the others are common to both. */
enum {
    FMU_INSTANTIATED = 1 << 0,
    FMU_INITIALIZATION = 1 << 1,
    FMU_STEP = 1 << 2,
    FMU_TERMINATED = 1 << 3,
    FMU_ERROR_STATE = 1 << 4,
    FMU_EVENT = 1 << 5,
    FMU_CONTINUOUS_TIME = 1 << 6
};
#define FMU_N_PHASES 7
#define FMU_ANY_PHASE ((1 << FMU_N_PHASES) - 1)

typedef enum { FMU_CO_SIMULATION, FMU_MODEL_EXCHANGE } fmu_interface;

/* How the caller's array of values is laid out: doubles (Real), ints (Integer; FMI 2.0 Boolean), or one
 * byte each (FMI 3.0 Boolean, a C99 bool, read as a byte so that a value other than 0 or 1 is refused,
 * not undefined). */
typedef enum { FMU_DOUBLES, FMU_INTS, FMU_BYTES } fmu_storage;

typedef struct fmu_instance fmu_instance;

/* What the shim provides: memory (zeroed, like calloc), and a log line with the status, the category name
 * and the message, which the shim passes on in its standard's form. phase_names[k] is the standard's name
 * of the phase 1 << k, for messages. */
typedef struct {
    void *(*allocate)(fmu_instance *inst, size_t count, size_t size);
    void (*release)(fmu_instance *inst, void *pointer);
    void (*log)(fmu_instance *inst, fmu_status status, const char *category, const char *message);
    const char *const *phase_names;
    const char *boolean_values; /* how the standard spells the two Booleans, for a refusal */
} fmu_host;

typedef struct fmu_snapshot fmu_snapshot;

struct fmu_instance {
    const fmu_model *model;
    const fmu_host *host;
    fmu_interface interface;
    fmu_snapshot *snapshots; /* the instance's FMU states, freed with it */
    char *name;
    unsigned log_categories;
    size_t section_offset[FMU_SECTION_COUNT];
    size_t slopes_offset;  /* the inputs' derivatives for the next step: doubles laid out as the inputs */
    size_t derived_offset;
    size_t block_size;
    unsigned char *block;              /* everything that Reset, Get/SetFMUstate and serialization cover */
    unsigned char *instantiated_block; /* the block as instantiation left it, for a reset */
    double *work;                      /* integrator and output scratch, allocated once */
    double *scratch_outputs;           /* parts of `work`: an output section computed before it is taken */
    double *scratch_derivatives;       /* the derivatives of the states, n_states */
    double *scratch_inputs;            /* two input sections: the inputs at a time of a step, and a copy */
    double *scratch_outputs_back;      /* a second output section: the outputs a little back along the motion */
    /* The variables a step computes, listed once so that a step's cost does not grow with the
     * parameters a model has (Vessel6DOF has 234 matrix and table elements). */
    const fmu_variable **real_outputs;
    size_t n_real_outputs;
    const fmu_variable **real_inputs; /* the inputs that may have derivatives */
    size_t n_real_inputs;
    int outputs_stale; /* Model Exchange: a state or an input has changed since the outputs were computed */
};

/* ---- life cycle ---- */

/* The log categories, as bits of a mask in the order of fmu_log_category_names. */
enum { FMU_LOG_ERROR = 1u << 0, FMU_LOG_WARNING = 1u << 1, FMU_LOG_CALLS = 1u << 2 };
#define FMU_LOG_NONE 0u
#define FMU_LOG_ALL (FMU_LOG_ERROR | FMU_LOG_WARNING | FMU_LOG_CALLS)

/* Sets up `inst` (whose memory the shim allocated and zeroed) for fmu_model_definition: allocates the data
 * block and scratch through host->allocate, applies the start values, logs the categories of the mask
 * `log_categories`; the instance is then in FMU_INSTANTIATED. Returns 0, or -1 when memory ran out
 * (fmu_instance_release frees what was allocated). */
int fmu_instance_init(fmu_instance *inst, const fmu_host *host, const char *name, fmu_interface interface,
                      unsigned log_categories);
/* Frees what fmu_instance_init and the FMU states allocated, not `inst` itself. */
void fmu_instance_release(fmu_instance *inst);

int fmu_phase(const fmu_instance *inst);
/* Whether the model has derivatives a solver integrates, and so Model Exchange: not a model that moves by
 * its exact flow. */
int fmu_has_model_exchange(void);
/* FMU_OK when the instance is of `interface` and in one of the `allowed` phases (and a logCalls line),
 * else an error naming what is wrong. */
fmu_status fmu_check_call(fmu_instance *inst, const char *function, int allowed, fmu_interface interface);
/* The same for a function of both interfaces. */
fmu_status fmu_check_phase(fmu_instance *inst, const char *function, int allowed);

/* ---- logging ---- */

/* The log categories, in the order of their bits; the first (errors) is always on. */
extern const char *const fmu_log_category_names[];
#define FMU_N_LOG_CATEGORIES 3u

fmu_status fmu_error(fmu_instance *inst, const char *function, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* A message that does not stop the instance, returned as `status` (FMU_WARNING or FMU_DISCARD). */
fmu_status fmu_warning(fmu_instance *inst, fmu_status status, const char *function, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
void fmu_log_call(fmu_instance *inst, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* Turns the named categories (all of them for none) on or off; those of the mask `always` stay on. */
fmu_status fmu_set_debug_logging(fmu_instance *inst, const char *function, int logging_on, size_t n_categories,
                                 const char *const categories[], unsigned always);

/* ---- the experiment and the phases ---- */

fmu_status fmu_setup_experiment(fmu_instance *inst, const char *function, int tolerance_defined, double tolerance,
                                double start_time, int stop_time_defined, double stop_time);
void fmu_enter_initialization(fmu_instance *inst);
/* Judges the parameters and start values, seeds the internal states and computes the outputs; the
 * instance is then in `next` (FMU_STEP for Co-Simulation, FMU_EVENT for Model Exchange). */
fmu_status fmu_exit_initialization(fmu_instance *inst, const char *function, int next);
void fmu_set_phase(fmu_instance *inst, int phase);
void fmu_reset(fmu_instance *inst);

/* ---- values ---- */

/* Reads or writes the variables `vr` of `type` from or into `values`. With arrays = 0 (FMI 2.0) every value
 * reference names one scalar and `values` holds nvr values; with arrays = 1 (FMI 3.0) a value reference may
 * name an array (the value reference of its first element; its other elements are no variables) or, when
 * reading a Real, the time (0), and `values` holds n_values values, which must be as many as the variables
 * take. A refused set changes nothing. */
fmu_status fmu_get_values(fmu_instance *inst, const char *function, fmu_type type, const unsigned vr[], size_t nvr,
                          void *values, fmu_storage storage, int arrays, size_t n_values);
fmu_status fmu_set_values(fmu_instance *inst, const char *function, fmu_type type, const unsigned vr[], size_t nvr,
                          const void *values, fmu_storage storage, int arrays, size_t n_values);
/* For a type no vesselfmu variable has: FMU_ERROR naming the first value reference (FMU_OK for none). */
fmu_status fmu_refuse_type(fmu_instance *inst, const char *function, const char *type_name, const unsigned vr[],
                           size_t nvr, const void *values);

/* ---- Co-Simulation ---- */

/* First-order hold (FMI 2.0 canInterpolateInputs): the first derivative of Real inputs at the start of the
 * next step, over which each input then follows u + du/dt (t - t_start) inside its bounds. order[i] must
 * be 1. At the end of that step the inputs hold the values their lines reached and the derivatives are 0
 * again: a derivative applies to the one step that follows it. */
fmu_status fmu_set_input_derivatives(fmu_instance *inst, const char *function, const unsigned vr[], size_t nvr,
                                     const int order[], const double values[]);
/* The first derivative of outputs that are states: the state's derivative at the current state and inputs.
 * order[i] must be 1; an output that is not a state has none. */
fmu_status fmu_get_output_derivatives(fmu_instance *inst, const char *function, const unsigned vr[], size_t nvr,
                                      const int order[], double values[]);

/* One communication step from t to t + h, by the model's exact flow or by the solver its settings choose. */
fmu_status fmu_do_step(fmu_instance *inst, const char *function, double t, double h);
double fmu_last_successful_time(const fmu_instance *inst);
/* Whether the FMU has reached the stop time of the experiment. */
int fmu_reached_stop_time(const fmu_instance *inst);

/* ---- Model Exchange ---- */

/* The continuous states are the model's whole state vector; their nominals are 1. The functions that take
 * an array check its length against it. */
size_t fmu_n_continuous_states(const fmu_instance *inst);
fmu_status fmu_set_time(fmu_instance *inst, const char *function, double time);
fmu_status fmu_set_continuous_states(fmu_instance *inst, const char *function, const double x[], size_t nx);
fmu_status fmu_get_continuous_states(fmu_instance *inst, const char *function, double x[], size_t nx);
fmu_status fmu_get_nominals(fmu_instance *inst, const char *function, double nominals[], size_t nx);
/* The derivatives at the current state and inputs, with no side effect: the same state gives the same
 * derivatives. A state where the model cannot give them (or gives non-finite ones) is FMU_DISCARD. */
fmu_status fmu_get_derivatives(fmu_instance *inst, const char *function, double dx[], size_t nx);
/* No model has event indicators: only ni = 0 is accepted. */
fmu_status fmu_get_event_indicators(fmu_instance *inst, const char *function, double z[], size_t ni);
/* A step event: *enter_event_mode is 1 when the model's projection would move the state by more than the
 * tolerance (a waypoint passed, a quaternion's norm drifted); the state is not changed here. */
fmu_status fmu_completed_integrator_step(fmu_instance *inst, const char *function, int *enter_event_mode);
/* In Event Mode: applies the projection. *values_changed says whether any state changed, *more_needed
 * whether it moved by more than the tolerance (then the projection is applied again by the next call). */
fmu_status fmu_update_discrete_states(fmu_instance *inst, const char *function, int *values_changed,
                                      int *more_needed);

/* ---- FMU states: copies of the data block, owned by the instance that made them ---- */

/* *state NULL: a new FMU state; else one of this instance's, overwritten. */
fmu_status fmu_get_state(fmu_instance *inst, const char *function, void **state);
fmu_status fmu_set_state(fmu_instance *inst, const char *function, void *state);
fmu_status fmu_free_state(fmu_instance *inst, const char *function, void **state);
fmu_status fmu_serialized_size(fmu_instance *inst, const char *function, void *state, size_t *size);
fmu_status fmu_serialize(fmu_instance *inst, const char *function, void *state, unsigned char *bytes, size_t size);
fmu_status fmu_deserialize(fmu_instance *inst, const char *function, const unsigned char *bytes, size_t size,
                           void **state);

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif

#endif
