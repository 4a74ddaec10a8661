/* One FMU binary's API, FMI 2.0 or FMI 3.0, behind one set of calls, so that a driver (fmi_fuzzer.c,
 * fmi_sanitizer_driver.c) states its scenarios and oracles once for both standards. Each call maps onto the standard's own function with the
 * standard's types; where the standards differ in what exists (FMI 2.0's fmi2SetupExperiment and status
 * queries, FMI 3.0's types no vesselfmu variable has, ...) the table says so: a NULL name, or a list of
 * variants. The statuses keep the numbering both standards share (OK 0 ... Fatal 4). */
#ifndef FMI_STANDARD_H
#define FMI_STANDARD_H

#include <stddef.h>

#include "fmi_api.h"

typedef enum { FMI_OK, FMI_WARNING, FMI_DISCARD, FMI_ERROR, FMI_FATAL, FMI_PENDING } fmi_status;

/* A log line of an instance, its message formatted. */
typedef void fmi_log_function(void *environment, fmi_status status, const char *message);

/* What an importer gives every instance it makes: where log lines go. Filled by fmi_host_init; it must
 * outlive the instances made with it (FMI 2.0 keeps a pointer to its callbacks). */
typedef struct {
    void *environment;
    fmi_log_function *log;
    fmi2CallbackFunctions fmi2;
} fmi_host;

/* The calls whose names a driver prints and expects in the FMU's error messages. */
typedef enum {
    FMI_INSTANTIATE_CO_SIMULATION, FMI_INSTANTIATE_MODEL_EXCHANGE, FMI_FREE_INSTANCE, FMI_SETUP_EXPERIMENT,
    FMI_ENTER_INITIALIZATION, FMI_EXIT_INITIALIZATION, FMI_TERMINATE, FMI_RESET, FMI_SET_DEBUG_LOGGING,
    FMI_GET_REAL, FMI_GET_INTEGER, FMI_GET_BOOLEAN, FMI_SET_REAL, FMI_SET_INTEGER, FMI_SET_BOOLEAN,
    FMI_GET_STATE, FMI_SET_STATE, FMI_FREE_STATE, FMI_SERIALIZED_SIZE, FMI_SERIALIZE, FMI_DESERIALIZE,
    FMI_DO_STEP, FMI_GET_REAL_STATUS, FMI_SET_INPUT_DERIVATIVES, FMI_GET_OUTPUT_DERIVATIVES,
    FMI_ENTER_EVENT_MODE, FMI_UPDATE_DISCRETE_STATES, FMI_ENTER_CONTINUOUS_TIME_MODE,
    FMI_COMPLETED_INTEGRATOR_STEP, FMI_SET_TIME, FMI_SET_CONTINUOUS_STATES, FMI_GET_DERIVATIVES,
    FMI_GET_EVENT_INDICATORS, FMI_GET_CONTINUOUS_STATES, FMI_GET_NOMINALS, FMI_GET_STRING, FMI_SET_STRING,
    FMI_GET_TERMINATED, FMI_N_CALLS
} fmi_call;

/* What fmi2NewDiscreteStates and fmi3UpdateDiscreteStates tell. */
typedef struct {
    int needed, terminate, nominals_changed, values_changed, next_time_defined;
    double next_time;
} fmi_event_info;

/* An instantiation with something wrong, and what the FMU must do with it. */
typedef struct {
    const char *what;
    int logged;     /* the refusal comes with a log line naming the function */
    int legal_for_model_exchange; /* the instantiation is a legal one where the model has Model Exchange */
} fmi_bad_instantiation;

typedef struct {
    int version; /* 2 or 3 */
    const char *name[FMI_N_CALLS]; /* NULL where the standard has no such function */
    /* FMI 3.0: a value reference names a whole array (nValues counts elements); the time has value reference 0 */
    int arrays;
    /* FMI 2.0 logs errors with loggingOn = fmi2False too; FMI 3.0 then calls logMessage not at all */
    int errors_logged_when_logging_off;
    /* FMI 3.0 (3.0.1 on) lets fmi3Get{VariableType} read in Instantiated; FMI 2.0 only from initialization on */
    int reads_when_instantiated;

    const char *(*get_version)(void);
    const char *(*get_types_platform)(void); /* FMI 2.0 only */

    void *(*instantiate)(const fmi_host *host, const char *name, int model_exchange, const char *token,
                         int logging_on);
    void (*free_instance)(void *c);
    fmi_status (*setup_experiment)(void *c, double start, int stop_defined, double stop); /* FMI 2.0 only */
    /* FMI 3.0 takes the experiment here; FMI 2.0 took it in setup_experiment and ignores the arguments */
    fmi_status (*enter_initialization)(void *c, double start, int stop_defined, double stop);
    fmi_status (*exit_initialization)(void *c);
    fmi_status (*terminate)(void *c);
    fmi_status (*reset)(void *c);
    fmi_status (*set_debug_logging)(void *c, int on, size_t n, const char *const categories[]);

    /* n_values: FMI 3.0's nValues; FMI 2.0 takes one value a reference and ignores it */
    fmi_status (*get_real)(void *c, const unsigned vr[], size_t nvr, double values[], size_t n_values);
    fmi_status (*get_integer)(void *c, const unsigned vr[], size_t nvr, int values[], size_t n_values);
    fmi_status (*get_boolean)(void *c, const unsigned vr[], size_t nvr, int values[], size_t n_values);
    fmi_status (*set_real)(void *c, const unsigned vr[], size_t nvr, const double values[], size_t n_values);
    fmi_status (*set_integer)(void *c, const unsigned vr[], size_t nvr, const int values[], size_t n_values);
    fmi_status (*set_boolean)(void *c, const unsigned vr[], size_t nvr, const int values[], size_t n_values);
    /* No vesselfmu variable is a String: both are refused, whatever their arguments */
    fmi_status (*get_string)(void *c, const unsigned vr[], size_t nvr, const char *values[], size_t n_values);
    fmi_status (*set_string)(void *c, const unsigned vr[], size_t nvr, const char *const values[], size_t n_values);

    fmi_status (*get_state)(void *c, void **state);
    fmi_status (*set_state)(void *c, void *state);
    fmi_status (*free_state)(void *c, void **state);
    fmi_status (*serialized_size)(void *c, void *state, size_t *size);
    fmi_status (*serialize)(void *c, void *state, unsigned char bytes[], size_t size);
    fmi_status (*deserialize)(void *c, const unsigned char bytes[], size_t size, void **state);

    /* FMI 3.0 returns the last successful time from the step itself; FMI 2.0 leaves it NaN (fmi2GetRealStatus) */
    fmi_status (*do_step)(void *c, double t, double h, double *last_successful_time);
    fmi_status (*get_last_successful_time)(void *c, double *time); /* FMI 2.0 only */
    /* FMI 2.0 only (fmi2GetBooleanStatus of fmi2Terminated); an FMI 3.0 step would say so in terminateSimulation */
    fmi_status (*get_terminated)(void *c, int *terminated);
    fmi_status (*set_input_derivatives)(void *c, const unsigned vr[], size_t nvr, const int orders[],
                                        const double values[]); /* FMI 2.0 only */
    fmi_status (*get_output_derivatives)(void *c, const unsigned vr[], size_t nvr, const int orders[],
                                         double values[], size_t n_values);

    fmi_status (*enter_event_mode)(void *c);
    fmi_status (*update_discrete_states)(void *c, fmi_event_info *info);
    fmi_status (*enter_continuous_time_mode)(void *c);
    fmi_status (*completed_integrator_step)(void *c, int *enter_event_mode, int *terminate);
    fmi_status (*set_time)(void *c, double t);
    fmi_status (*set_continuous_states)(void *c, const double x[], size_t n);
    fmi_status (*get_derivatives)(void *c, double dx[], size_t n);
    fmi_status (*get_event_indicators)(void *c, double z[], size_t n);
    fmi_status (*get_continuous_states)(void *c, double x[], size_t n);
    fmi_status (*get_nominals)(void *c, double nominals[], size_t n);

    /* Functions no vesselfmu FMU provides, or of types no variable has: each is refused, whatever its
     * arguments (vr: a value reference of some variable). */
    const char *const *unprovided;
    size_t n_unprovided;
    fmi_status (*call_unprovided)(size_t which, void *c, unsigned vr);

    /* Status queries (FMI 2.0 only): fmi2GetStatus ... fmi2GetStringStatus, of a status kind */
    const char *const *status_queries;
    size_t n_status_queries;
    fmi_status (*query_status)(size_t which, void *c, int kind);

    const fmi_bad_instantiation *bad_instantiations;
    size_t n_bad_instantiations;
    void *(*instantiate_badly)(size_t which, const fmi_host *host, const char *token);
} fmi_standard;

/* The standard of the loaded library (an FMI 3.0 binary exports fmi3GetVersion), its functions found; NULL
 * and the name of the first missing function in *missing if the library lacks one. */
const fmi_standard *fmi_standard_load(void *library, const char **missing);

void fmi_host_init(fmi_host *host, void *environment, fmi_log_function *log);

const char *fmi_status_name(const fmi_standard *standard, fmi_status status);

#endif
