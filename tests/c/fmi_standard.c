/* The FMI 2.0 and FMI 3.0 calls behind fmi_standard.h: each a thin wrapper converting the neutral types into
 * the standard's. */
#define _POSIX_C_SOURCE 200809L

#include "fmi_standard.h"

#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static fmi2_api F2;
static fmi3_api F3;

const char *fmi_status_name(const fmi_standard *standard, fmi_status status)
{
    static const char *const names[2][6] = {
        {"fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"},
        {"fmi3OK", "fmi3Warning", "fmi3Discard", "fmi3Error", "fmi3Fatal", "(not an fmi3Status)"}};
    if ((int)status < 0 || (int)status > 5) return "(not a status)";
    return names[standard->version == 3][status];
}

/* ---- the host's loggers ---- */

static void fmi2_logger(fmi2ComponentEnvironment environment, fmi2String instance_name, fmi2Status status,
                        fmi2String category, fmi2String message, ...)
{
    const fmi_host *host = (const fmi_host *)environment;
    char text[1024];
    va_list args;
    (void)instance_name;
    (void)category;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "(null message)", args);
    va_end(args);
    host->log(host->environment, (fmi_status)status, text);
}

static void fmi3_logger(fmi3InstanceEnvironment environment, fmi3Status status, fmi3String category,
                        fmi3String message)
{
    const fmi_host *host = (const fmi_host *)environment;
    (void)category;
    host->log(host->environment, (fmi_status)status, message ? message : "(null message)");
}

void fmi_host_init(fmi_host *host, void *environment, fmi_log_function *log)
{
    memset(host, 0, sizeof *host);
    host->environment = environment;
    host->log = log;
    host->fmi2.logger = fmi2_logger;
    host->fmi2.allocateMemory = calloc;
    host->fmi2.freeMemory = free;
    host->fmi2.componentEnvironment = host;
}

/* ---- FMI 2.0 ---- */

static const char *fmi2_get_version(void) { return F2.getVersion(); }
static const char *fmi2_get_types_platform(void) { return F2.getTypesPlatform(); }

static void *fmi2_instantiate(const fmi_host *host, const char *name, int model_exchange, const char *token,
                              int logging_on)
{
    return F2.instantiate(name, model_exchange ? fmi2ModelExchange : fmi2CoSimulation, token, "", &host->fmi2,
                          fmi2False, logging_on ? fmi2True : fmi2False);
}

static void fmi2_free_instance(void *c) { F2.freeInstance(c); }

static fmi_status fmi2_setup_experiment(void *c, double start, int stop_defined, double stop)
{
    return (fmi_status)F2.setupExperiment(c, fmi2False, 0.0, start, stop_defined ? fmi2True : fmi2False, stop);
}

static fmi_status fmi2_enter_initialization(void *c, double start, int stop_defined, double stop)
{
    (void)start;
    (void)stop_defined;
    (void)stop;
    return (fmi_status)F2.enterInitializationMode(c);
}

static fmi_status fmi2_exit_initialization(void *c) { return (fmi_status)F2.exitInitializationMode(c); }
static fmi_status fmi2_terminate(void *c) { return (fmi_status)F2.terminate(c); }
static fmi_status fmi2_reset(void *c) { return (fmi_status)F2.reset(c); }

static fmi_status fmi2_set_debug_logging(void *c, int on, size_t n, const char *const categories[])
{
    /* fmi2String categories[] is an array of const char *; the FMU does not write it */
    return (fmi_status)F2.setDebugLogging(c, on ? fmi2True : fmi2False, n, (const fmi2String *)categories);
}

static fmi_status fmi2_get_real(void *c, const unsigned vr[], size_t nvr, double values[], size_t n_values)
{
    (void)n_values;
    return (fmi_status)F2.getReal(c, vr, nvr, values);
}

static fmi_status fmi2_get_integer(void *c, const unsigned vr[], size_t nvr, int values[], size_t n_values)
{
    (void)n_values;
    return (fmi_status)F2.getInteger(c, vr, nvr, values);
}

static fmi_status fmi2_get_boolean(void *c, const unsigned vr[], size_t nvr, int values[], size_t n_values)
{
    (void)n_values;
    return (fmi_status)F2.getBoolean(c, vr, nvr, values);
}

static fmi_status fmi2_set_real(void *c, const unsigned vr[], size_t nvr, const double values[], size_t n_values)
{
    (void)n_values;
    return (fmi_status)F2.setReal(c, vr, nvr, values);
}

static fmi_status fmi2_set_integer(void *c, const unsigned vr[], size_t nvr, const int values[], size_t n_values)
{
    (void)n_values;
    return (fmi_status)F2.setInteger(c, vr, nvr, values);
}

static fmi_status fmi2_set_boolean(void *c, const unsigned vr[], size_t nvr, const int values[], size_t n_values)
{
    (void)n_values;
    return (fmi_status)F2.setBoolean(c, vr, nvr, values);
}

static fmi_status fmi2_get_string(void *c, const unsigned vr[], size_t nvr, const char *values[], size_t n_values)
{
    (void)n_values;
    return (fmi_status)F2.getString(c, vr, nvr, values);
}

static fmi_status fmi2_set_string(void *c, const unsigned vr[], size_t nvr, const char *const values[],
                                  size_t n_values)
{
    (void)n_values;
    return (fmi_status)F2.setString(c, vr, nvr, (const fmi2String *)values);
}

static fmi_status fmi2_get_state(void *c, void **state) { return (fmi_status)F2.getFMUstate(c, state); }
static fmi_status fmi2_set_state(void *c, void *state) { return (fmi_status)F2.setFMUstate(c, state); }
static fmi_status fmi2_free_state(void *c, void **state) { return (fmi_status)F2.freeFMUstate(c, state); }

static fmi_status fmi2_serialized_size(void *c, void *state, size_t *size)
{
    return (fmi_status)F2.serializedFMUstateSize(c, state, size);
}

static fmi_status fmi2_serialize(void *c, void *state, unsigned char bytes[], size_t size)
{
    return (fmi_status)F2.serializeFMUstate(c, state, (fmi2Byte *)bytes, size);
}

static fmi_status fmi2_deserialize(void *c, const unsigned char bytes[], size_t size, void **state)
{
    return (fmi_status)F2.deSerializeFMUstate(c, (const fmi2Byte *)bytes, size, state);
}

static fmi_status fmi2_do_step(void *c, double t, double h, double *last_successful_time)
{
    *last_successful_time = NAN;
    return (fmi_status)F2.doStep(c, t, h, fmi2False);
}

static fmi_status fmi2_get_last_successful_time(void *c, double *time)
{
    return (fmi_status)F2.getRealStatus(c, fmi2LastSuccessfulTime, time);
}

static fmi_status fmi2_get_terminated(void *c, int *terminated)
{
    return (fmi_status)F2.getBooleanStatus(c, fmi2Terminated, terminated);
}

static fmi_status fmi2_set_input_derivatives(void *c, const unsigned vr[], size_t nvr, const int orders[],
                                             const double values[])
{
    return (fmi_status)F2.setRealInputDerivatives(c, vr, nvr, orders, values);
}

static fmi_status fmi2_get_output_derivatives(void *c, const unsigned vr[], size_t nvr, const int orders[],
                                              double values[], size_t n_values)
{
    (void)n_values;
    return (fmi_status)F2.getRealOutputDerivatives(c, vr, nvr, orders, values);
}

static fmi_status fmi2_enter_event_mode(void *c) { return (fmi_status)F2.enterEventMode(c); }

static fmi_status fmi2_update_discrete_states(void *c, fmi_event_info *info)
{
    fmi2EventInfo e;
    fmi2Status s;
    memset(&e, 0x5a, sizeof e); /* what the FMU does not write shows */
    s = F2.newDiscreteStates(c, info ? &e : NULL);
    if (info) {
        info->needed = e.newDiscreteStatesNeeded;
        info->terminate = e.terminateSimulation;
        info->nominals_changed = e.nominalsOfContinuousStatesChanged;
        info->values_changed = e.valuesOfContinuousStatesChanged;
        info->next_time_defined = e.nextEventTimeDefined;
        info->next_time = e.nextEventTime;
    }
    return (fmi_status)s;
}

static fmi_status fmi2_enter_continuous_time_mode(void *c) { return (fmi_status)F2.enterContinuousTimeMode(c); }

static fmi_status fmi2_completed_integrator_step(void *c, int *enter_event_mode, int *terminate)
{
    return (fmi_status)F2.completedIntegratorStep(c, fmi2True, enter_event_mode, terminate);
}

static fmi_status fmi2_set_time(void *c, double t) { return (fmi_status)F2.setTime(c, t); }

static fmi_status fmi2_set_continuous_states(void *c, const double x[], size_t n)
{
    return (fmi_status)F2.setContinuousStates(c, x, n);
}

static fmi_status fmi2_get_derivatives(void *c, double dx[], size_t n)
{
    return (fmi_status)F2.getDerivatives(c, dx, n);
}

static fmi_status fmi2_get_event_indicators(void *c, double z[], size_t n)
{
    return (fmi_status)F2.getEventIndicators(c, z, n);
}

static fmi_status fmi2_get_continuous_states(void *c, double x[], size_t n)
{
    return (fmi_status)F2.getContinuousStates(c, x, n);
}

static fmi_status fmi2_get_nominals(void *c, double nominals[], size_t n)
{
    return (fmi_status)F2.getNominalsOfContinuousStates(c, nominals, n);
}

static const char *const fmi2_unprovided[] = {"fmi2CancelStep", "fmi2GetDirectionalDerivative", "fmi2GetString",
                                              "fmi2SetString"};

static fmi_status fmi2_call_unprovided(size_t which, void *c, unsigned vr)
{
    double value = 0.0;
    fmi2String text = "x";
    switch (which) {
    case 0: return (fmi_status)F2.cancelStep(c);
    case 1: return (fmi_status)F2.getDirectionalDerivative(c, &vr, 1, &vr, 1, &value, &value);
    case 2: return (fmi_status)F2.getString(c, &vr, 1, &text);
    default: return (fmi_status)F2.setString(c, &vr, 1, &text);
    }
}

static const char *const fmi2_status_queries[] = {"fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
                                                  "fmi2GetBooleanStatus", "fmi2GetStringStatus"};

static fmi_status fmi2_query_status(size_t which, void *c, int kind)
{
    fmi2Status status_value = fmi2OK;
    fmi2Real real = 0.0;
    fmi2Integer integer = 0;
    fmi2Boolean boolean = 0;
    fmi2String string = NULL;
    switch (which) {
    case 0: return (fmi_status)F2.getStatus(c, (fmi2StatusKind)kind, &status_value);
    case 1: return (fmi_status)F2.getRealStatus(c, (fmi2StatusKind)kind, &real);
    case 2: return (fmi_status)F2.getIntegerStatus(c, (fmi2StatusKind)kind, &integer);
    case 3: return (fmi_status)F2.getBooleanStatus(c, (fmi2StatusKind)kind, &boolean);
    default: return (fmi_status)F2.getStringStatus(c, (fmi2StatusKind)kind, &string);
    }
}

static const fmi_bad_instantiation fmi2_bad_instantiations[] = {
    {"a wrong GUID", 1, 0}, {"fmi2ModelExchange", 1, 1}, {"a NULL instance name", 1, 0},
    {"an empty instance name", 1, 0}, {"NULL callbacks", 0, 0}, {"no allocateMemory", 0, 0}};

static void *fmi2_instantiate_badly(size_t which, const fmi_host *host, const char *token)
{
    fmi2CallbackFunctions no_allocator = host->fmi2;
    no_allocator.allocateMemory = NULL;
    switch (which) {
    case 0: return fmi2_instantiate(host, "x", 0, "{00000000-0000-0000-0000-000000000000}", 0);
    case 1: return fmi2_instantiate(host, "x", 1, token, 0);
    case 2: return fmi2_instantiate(host, NULL, 0, token, 0);
    case 3: return fmi2_instantiate(host, "", 0, token, 0);
    case 4: return F2.instantiate("x", fmi2CoSimulation, token, "", NULL, fmi2False, fmi2False);
    default: return F2.instantiate("x", fmi2CoSimulation, token, "", &no_allocator, fmi2False, fmi2False);
    }
}

static const fmi_standard fmi2 = {
    2,
    {"fmi2Instantiate", "fmi2Instantiate", "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
     "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2SetDebugLogging", "fmi2GetReal",
     "fmi2GetInteger", "fmi2GetBoolean", "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean", "fmi2GetFMUstate",
     "fmi2SetFMUstate", "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate",
     "fmi2DeSerializeFMUstate", "fmi2DoStep", "fmi2GetRealStatus", "fmi2SetRealInputDerivatives",
     "fmi2GetRealOutputDerivatives", "fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode",
     "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates", "fmi2GetDerivatives",
     "fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2GetNominalsOfContinuousStates", "fmi2GetString",
     "fmi2SetString", "fmi2GetBooleanStatus"},
    0,
    1,
    0,
    fmi2_get_version, fmi2_get_types_platform,
    fmi2_instantiate, fmi2_free_instance, fmi2_setup_experiment, fmi2_enter_initialization,
    fmi2_exit_initialization, fmi2_terminate, fmi2_reset, fmi2_set_debug_logging,
    fmi2_get_real, fmi2_get_integer, fmi2_get_boolean, fmi2_set_real, fmi2_set_integer, fmi2_set_boolean,
    fmi2_get_string, fmi2_set_string, fmi2_get_state, fmi2_set_state, fmi2_free_state, fmi2_serialized_size, fmi2_serialize, fmi2_deserialize,
    fmi2_do_step, fmi2_get_last_successful_time, fmi2_get_terminated, fmi2_set_input_derivatives, fmi2_get_output_derivatives,
    fmi2_enter_event_mode, fmi2_update_discrete_states, fmi2_enter_continuous_time_mode,
    fmi2_completed_integrator_step, fmi2_set_time, fmi2_set_continuous_states, fmi2_get_derivatives,
    fmi2_get_event_indicators, fmi2_get_continuous_states, fmi2_get_nominals,
    fmi2_unprovided, sizeof fmi2_unprovided / sizeof fmi2_unprovided[0], fmi2_call_unprovided,
    fmi2_status_queries, sizeof fmi2_status_queries / sizeof fmi2_status_queries[0], fmi2_query_status,
    fmi2_bad_instantiations, sizeof fmi2_bad_instantiations / sizeof fmi2_bad_instantiations[0],
    fmi2_instantiate_badly,
};

/* ---- FMI 3.0 ---- */

static const char *fmi3_get_version(void) { return F3.getVersion(); }

static void *fmi3_instantiate(const fmi_host *host, const char *name, int model_exchange, const char *token,
                              int logging_on)
{
    fmi_host *environment = (fmi_host *)host; /* the FMU hands it back to fmi3_logger, which only reads it */
    if (model_exchange)
        return F3.instantiateModelExchange(name, token, NULL, fmi3False, logging_on != 0, environment, fmi3_logger);
    return F3.instantiateCoSimulation(name, token, NULL, fmi3False, logging_on != 0, fmi3False, fmi3False, NULL, 0,
                                      environment, fmi3_logger, NULL);
}

static void fmi3_free_instance(void *c) { F3.freeInstance(c); }

static fmi_status fmi3_enter_initialization(void *c, double start, int stop_defined, double stop)
{
    return (fmi_status)F3.enterInitializationMode(c, fmi3False, 0.0, start, stop_defined != 0, stop);
}

static fmi_status fmi3_exit_initialization(void *c) { return (fmi_status)F3.exitInitializationMode(c); }
static fmi_status fmi3_terminate(void *c) { return (fmi_status)F3.terminate(c); }
static fmi_status fmi3_reset(void *c) { return (fmi_status)F3.reset(c); }

static fmi_status fmi3_set_debug_logging(void *c, int on, size_t n, const char *const categories[])
{
    return (fmi_status)F3.setDebugLogging(c, on != 0, n, (const fmi3String *)categories);
}

static fmi_status fmi3_get_real(void *c, const unsigned vr[], size_t nvr, double values[], size_t n_values)
{
    return (fmi_status)F3.getFloat64(c, vr, nvr, values, n_values);
}

static fmi_status fmi3_get_integer(void *c, const unsigned vr[], size_t nvr, int values[], size_t n_values)
{
    return (fmi_status)F3.getInt32(c, vr, nvr, values, n_values);
}

/* fmi3Boolean is a bool: the values go through an array of that type, as many as the caller's (NULL stays NULL). */
static fmi_status fmi3_get_boolean(void *c, const unsigned vr[], size_t nvr, int values[], size_t n_values)
{
    fmi3Boolean *b = values ? (fmi3Boolean *)calloc(n_values + 1, sizeof(fmi3Boolean)) : NULL;
    fmi3Status s;
    size_t i;
    if (values && !b) return FMI_FATAL;
    s = F3.getBoolean(c, vr, nvr, b, n_values);
    for (i = 0; values && i < n_values; i++) values[i] = b[i];
    free(b);
    return (fmi_status)s;
}

static fmi_status fmi3_set_real(void *c, const unsigned vr[], size_t nvr, const double values[], size_t n_values)
{
    return (fmi_status)F3.setFloat64(c, vr, nvr, values, n_values);
}

static fmi_status fmi3_set_integer(void *c, const unsigned vr[], size_t nvr, const int values[], size_t n_values)
{
    return (fmi_status)F3.setInt32(c, vr, nvr, values, n_values);
}

static fmi_status fmi3_set_boolean(void *c, const unsigned vr[], size_t nvr, const int values[], size_t n_values)
{
    fmi3Boolean *b = values ? (fmi3Boolean *)calloc(n_values + 1, sizeof(fmi3Boolean)) : NULL;
    fmi3Status s;
    size_t i;
    if (values && !b) return FMI_FATAL;
    for (i = 0; values && i < n_values; i++) b[i] = values[i] != 0;
    s = F3.setBoolean(c, vr, nvr, b, n_values);
    free(b);
    return (fmi_status)s;
}

static fmi_status fmi3_get_string(void *c, const unsigned vr[], size_t nvr, const char *values[], size_t n_values)
{
    return (fmi_status)F3.getString(c, vr, nvr, values, n_values);
}

static fmi_status fmi3_set_string(void *c, const unsigned vr[], size_t nvr, const char *const values[],
                                  size_t n_values)
{
    return (fmi_status)F3.setString(c, vr, nvr, (const fmi3String *)values, n_values);
}

static fmi_status fmi3_get_state(void *c, void **state) { return (fmi_status)F3.getFMUState(c, state); }
static fmi_status fmi3_set_state(void *c, void *state) { return (fmi_status)F3.setFMUState(c, state); }
static fmi_status fmi3_free_state(void *c, void **state) { return (fmi_status)F3.freeFMUState(c, state); }

static fmi_status fmi3_serialized_size(void *c, void *state, size_t *size)
{
    return (fmi_status)F3.serializedFMUStateSize(c, state, size);
}

static fmi_status fmi3_serialize(void *c, void *state, unsigned char bytes[], size_t size)
{
    return (fmi_status)F3.serializeFMUState(c, state, bytes, size);
}

static fmi_status fmi3_deserialize(void *c, const unsigned char bytes[], size_t size, void **state)
{
    return (fmi_status)F3.deserializeFMUState(c, bytes, size, state);
}

static fmi_status fmi3_do_step(void *c, double t, double h, double *last_successful_time)
{
    fmi3Boolean event = fmi3True, terminate = fmi3True, early = fmi3True;
    return (fmi_status)F3.doStep(c, t, h, fmi3False, &event, &terminate, &early, last_successful_time);
}

static fmi_status fmi3_get_output_derivatives(void *c, const unsigned vr[], size_t nvr, const int orders[],
                                              double values[], size_t n_values)
{
    return (fmi_status)F3.getOutputDerivatives(c, vr, nvr, orders, values, n_values);
}

static fmi_status fmi3_enter_event_mode(void *c) { return (fmi_status)F3.enterEventMode(c); }

static fmi_status fmi3_update_discrete_states(void *c, fmi_event_info *info)
{
    fmi3Boolean needed = fmi3True, terminate = fmi3True, nominals = fmi3True, values = fmi3True, defined = fmi3True;
    fmi3Float64 next = NAN;
    const fmi3Status s = info ? F3.updateDiscreteStates(c, &needed, &terminate, &nominals, &values, &defined, &next)
                              : F3.updateDiscreteStates(c, NULL, NULL, NULL, NULL, NULL, NULL);
    if (info) {
        info->needed = needed;
        info->terminate = terminate;
        info->nominals_changed = nominals;
        info->values_changed = values;
        info->next_time_defined = defined;
        info->next_time = next;
    }
    return (fmi_status)s;
}

static fmi_status fmi3_enter_continuous_time_mode(void *c) { return (fmi_status)F3.enterContinuousTimeMode(c); }

static fmi_status fmi3_completed_integrator_step(void *c, int *enter_event_mode, int *terminate)
{
    fmi3Boolean enter = fmi3False, stop = fmi3True;
    const fmi3Status s = F3.completedIntegratorStep(c, fmi3True, &enter, &stop);
    *enter_event_mode = enter;
    *terminate = stop;
    return (fmi_status)s;
}

static fmi_status fmi3_set_time(void *c, double t) { return (fmi_status)F3.setTime(c, t); }

static fmi_status fmi3_set_continuous_states(void *c, const double x[], size_t n)
{
    return (fmi_status)F3.setContinuousStates(c, x, n);
}

static fmi_status fmi3_get_derivatives(void *c, double dx[], size_t n)
{
    return (fmi_status)F3.getContinuousStateDerivatives(c, dx, n);
}

static fmi_status fmi3_get_event_indicators(void *c, double z[], size_t n)
{
    return (fmi_status)F3.getEventIndicators(c, z, n);
}

static fmi_status fmi3_get_continuous_states(void *c, double x[], size_t n)
{
    return (fmi_status)F3.getContinuousStates(c, x, n);
}

static fmi_status fmi3_get_nominals(void *c, double nominals[], size_t n)
{
    return (fmi_status)F3.getNominalsOfContinuousStates(c, nominals, n);
}

static const char *const fmi3_unprovided[] = {
    "fmi3GetFloat32", "fmi3GetInt8", "fmi3GetUInt8", "fmi3GetInt16", "fmi3GetUInt16", "fmi3GetUInt32",
    "fmi3GetInt64", "fmi3GetUInt64", "fmi3GetString", "fmi3GetBinary", "fmi3GetClock", "fmi3SetFloat32",
    "fmi3SetInt8", "fmi3SetUInt8", "fmi3SetInt16", "fmi3SetUInt16", "fmi3SetUInt32", "fmi3SetInt64",
    "fmi3SetUInt64", "fmi3SetString", "fmi3SetBinary", "fmi3SetClock", "fmi3GetIntervalDecimal",
    "fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative", "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode", "fmi3EvaluateDiscreteStates", "fmi3GetNumberOfVariableDependencies"};

/* Room for one value of any type, the way the caller of each function provides it. */
typedef union {
    fmi3Float32 f32;
    fmi3Int8 i8;
    fmi3UInt8 u8;
    fmi3Int16 i16;
    fmi3UInt16 u16;
    fmi3UInt32 u32;
    fmi3Int64 i64;
    fmi3UInt64 u64;
    fmi3String string;
    fmi3Binary binary;
    fmi3Clock clock;
    fmi3Float64 f64;
    fmi3IntervalQualifier qualifier;
} any_value;

static fmi_status fmi3_call_unprovided(size_t which, void *c, unsigned vr)
{
    any_value v, w;
    size_t size = 1, n = 0;
    static const fmi3Byte byte = 1;
    memset(&v, 0, sizeof v);
    memset(&w, 0, sizeof w);
    switch (which) {
    case 0: return (fmi_status)F3.getFloat32(c, &vr, 1, &v.f32, 1);
    case 1: return (fmi_status)F3.getInt8(c, &vr, 1, &v.i8, 1);
    case 2: return (fmi_status)F3.getUInt8(c, &vr, 1, &v.u8, 1);
    case 3: return (fmi_status)F3.getInt16(c, &vr, 1, &v.i16, 1);
    case 4: return (fmi_status)F3.getUInt16(c, &vr, 1, &v.u16, 1);
    case 5: return (fmi_status)F3.getUInt32(c, &vr, 1, &v.u32, 1);
    case 6: return (fmi_status)F3.getInt64(c, &vr, 1, &v.i64, 1);
    case 7: return (fmi_status)F3.getUInt64(c, &vr, 1, &v.u64, 1);
    case 8: return (fmi_status)F3.getString(c, &vr, 1, &v.string, 1);
    case 9: return (fmi_status)F3.getBinary(c, &vr, 1, &size, &v.binary, 1);
    case 10: return (fmi_status)F3.getClock(c, &vr, 1, &v.clock);
    case 11: v.f32 = 1.0f; return (fmi_status)F3.setFloat32(c, &vr, 1, &v.f32, 1);
    case 12: v.i8 = 1; return (fmi_status)F3.setInt8(c, &vr, 1, &v.i8, 1);
    case 13: v.u8 = 1; return (fmi_status)F3.setUInt8(c, &vr, 1, &v.u8, 1);
    case 14: v.i16 = 1; return (fmi_status)F3.setInt16(c, &vr, 1, &v.i16, 1);
    case 15: v.u16 = 1; return (fmi_status)F3.setUInt16(c, &vr, 1, &v.u16, 1);
    case 16: v.u32 = 1; return (fmi_status)F3.setUInt32(c, &vr, 1, &v.u32, 1);
    case 17: v.i64 = 1; return (fmi_status)F3.setInt64(c, &vr, 1, &v.i64, 1);
    case 18: v.u64 = 1; return (fmi_status)F3.setUInt64(c, &vr, 1, &v.u64, 1);
    case 19: v.string = "x"; return (fmi_status)F3.setString(c, &vr, 1, &v.string, 1);
    case 20: v.binary = &byte; return (fmi_status)F3.setBinary(c, &vr, 1, &size, &v.binary, 1);
    case 21: v.clock = fmi3ClockActive; return (fmi_status)F3.setClock(c, &vr, 1, &v.clock);
    case 22: return (fmi_status)F3.getIntervalDecimal(c, &vr, 1, &v.f64, &w.qualifier);
    case 23: return (fmi_status)F3.getDirectionalDerivative(c, &vr, 1, &vr, 1, &v.f64, 1, &w.f64, 1);
    case 24: return (fmi_status)F3.getAdjointDerivative(c, &vr, 1, &vr, 1, &v.f64, 1, &w.f64, 1);
    case 25: return (fmi_status)F3.enterConfigurationMode(c);
    case 26: return (fmi_status)F3.exitConfigurationMode(c);
    case 27: return (fmi_status)F3.evaluateDiscreteStates(c);
    default: return (fmi_status)F3.getNumberOfVariableDependencies(c, vr, &n);
    }
}

static const fmi_bad_instantiation fmi3_bad_instantiations[] = {
    {"a wrong instantiation token", 1, 0}, {"fmi3InstantiateModelExchange", 1, 1},
    {"a NULL instance name", 1, 0}, {"an empty instance name", 1, 0}, {"eventModeUsed = fmi3True", 1, 0},
    {"required intermediate variables", 1, 0}, {"fmi3InstantiateScheduledExecution", 1, 0}};

static void *fmi3_instantiate_badly(size_t which, const fmi_host *host, const char *token)
{
    fmi_host *environment = (fmi_host *)host;
    const fmi3ValueReference required = 1;
    switch (which) {
    case 0: return fmi3_instantiate(host, "x", 0, "{00000000-0000-0000-0000-000000000000}", 1);
    case 1: return fmi3_instantiate(host, "x", 1, token, 1);
    case 2: return fmi3_instantiate(host, NULL, 0, token, 1);
    case 3: return fmi3_instantiate(host, "", 0, token, 1);
    case 4: return F3.instantiateCoSimulation("x", token, NULL, fmi3False, fmi3True, fmi3True, fmi3False, NULL, 0,
                                              environment, fmi3_logger, NULL);
    case 5: return F3.instantiateCoSimulation("x", token, NULL, fmi3False, fmi3True, fmi3False, fmi3False, &required,
                                              1, environment, fmi3_logger, NULL);
    default: return F3.instantiateScheduledExecution("x", token, NULL, fmi3False, fmi3True, environment, fmi3_logger,
                                                     NULL, NULL, NULL);
    }
}

static const fmi_standard fmi3 = {
    3,
    {"fmi3InstantiateCoSimulation", "fmi3InstantiateModelExchange", "fmi3FreeInstance", NULL,
     "fmi3EnterInitializationMode", "fmi3ExitInitializationMode", "fmi3Terminate", "fmi3Reset",
     "fmi3SetDebugLogging", "fmi3GetFloat64", "fmi3GetInt32", "fmi3GetBoolean", "fmi3SetFloat64", "fmi3SetInt32",
     "fmi3SetBoolean", "fmi3GetFMUState", "fmi3SetFMUState", "fmi3FreeFMUState", "fmi3SerializedFMUStateSize",
     "fmi3SerializeFMUState", "fmi3DeserializeFMUState", "fmi3DoStep", NULL, NULL, "fmi3GetOutputDerivatives",
     "fmi3EnterEventMode", "fmi3UpdateDiscreteStates", "fmi3EnterContinuousTimeMode", "fmi3CompletedIntegratorStep",
     "fmi3SetTime", "fmi3SetContinuousStates", "fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators",
     "fmi3GetContinuousStates", "fmi3GetNominalsOfContinuousStates", "fmi3GetString", "fmi3SetString", NULL},
    1,
    0,
    1,
    fmi3_get_version, NULL,
    fmi3_instantiate, fmi3_free_instance, NULL, fmi3_enter_initialization,
    fmi3_exit_initialization, fmi3_terminate, fmi3_reset, fmi3_set_debug_logging,
    fmi3_get_real, fmi3_get_integer, fmi3_get_boolean, fmi3_set_real, fmi3_set_integer, fmi3_set_boolean,
    fmi3_get_string, fmi3_set_string, fmi3_get_state, fmi3_set_state, fmi3_free_state, fmi3_serialized_size, fmi3_serialize, fmi3_deserialize,
    fmi3_do_step, NULL, NULL, NULL, fmi3_get_output_derivatives,
    fmi3_enter_event_mode, fmi3_update_discrete_states, fmi3_enter_continuous_time_mode,
    fmi3_completed_integrator_step, fmi3_set_time, fmi3_set_continuous_states, fmi3_get_derivatives,
    fmi3_get_event_indicators, fmi3_get_continuous_states, fmi3_get_nominals,
    fmi3_unprovided, sizeof fmi3_unprovided / sizeof fmi3_unprovided[0], fmi3_call_unprovided,
    NULL, 0, NULL,
    fmi3_bad_instantiations, sizeof fmi3_bad_instantiations / sizeof fmi3_bad_instantiations[0],
    fmi3_instantiate_badly,
};

const fmi_standard *fmi_standard_load(void *library, const char **missing)
{
    if (dlsym(library, "fmi3GetVersion")) {
        *missing = fmi3_api_load(library, &F3);
        return *missing ? NULL : &fmi3;
    }
    *missing = fmi2_api_load(library, &F2);
    return *missing ? NULL : &fmi2;
}
