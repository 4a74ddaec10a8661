/* The FMI 2.0 API of every vesselfmu FMU, Co-Simulation and Model Exchange in one binary: a thin shim on
 * the version-independent core (fmu_instance.h).
 *
 * Each function checks that its instance exists, is of the interface the function belongs to and is in a
 * state that allows it (FMI 2.0 sections 3.2.3 and 4.2.4), converts the FMI 2.0 types, statuses and
 * callbacks into the core's and names itself in every message; what an instance is and does is the
 * core's. A model that moves by its exact flow (the generators) has no Model Exchange: fmi2Instantiate
 * refuses fmi2ModelExchange for it. */
#include <string.h>

#include "fmi2Functions.h"
#include "fmu_instance.h"

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

/* An FMI 2.0 instance: the core's instance first, so that the core's callbacks find the rest. */
typedef struct {
    fmu_instance core;
    fmi2CallbackFunctions callbacks;
} instance;

/* The states of the FMI 2.0 state machines, by the core's phase bits. */
static const char *const phase_names[FMU_N_PHASES] = {
    "instantiated", "initializationMode", "stepComplete", "terminated", "error", "eventMode", "continuousTimeMode"};

static void *allocate(fmu_instance *core, size_t count, size_t size)
{
    return ((instance *)(void *)core)->callbacks.allocateMemory(count, size);
}

static void release(fmu_instance *core, void *pointer) { ((instance *)(void *)core)->callbacks.freeMemory(pointer); }

static fmi2Status status_of(fmu_status s)
{
    switch (s) {
    case FMU_OK: return fmi2OK;
    case FMU_WARNING: return fmi2Warning;
    case FMU_DISCARD: return fmi2Discard;
    default: return fmi2Error;
    }
}

static void log_line(fmu_instance *core, fmu_status status, const char *category, const char *message)
{
    const instance *inst = (const instance *)(const void *)core;
    /* The logger treats its message as a printf format: pass ours through "%s". */
    if (inst->callbacks.logger)
        inst->callbacks.logger(inst->callbacks.componentEnvironment, core->name, status_of(status), category, "%s",
                               message);
}

static const fmu_host host = {allocate, release, log_line, phase_names, "fmi2True or fmi2False"};

/* A function of both interfaces. */
#define ENTER(c, function, allowed)                                                        \
    instance *inst = (instance *)(c);                                                      \
    if (!inst) return fmi2Error;                                                           \
    if (fmu_check_phase(&inst->core, function, allowed) != FMU_OK) return fmi2Error

/* A function of one interface: Co-Simulation or Model Exchange. */
#define ENTER_FOR(interface, c, function, allowed)                                          \
    instance *inst = (instance *)(c);                                                      \
    if (!inst) return fmi2Error;                                                           \
    if (fmu_check_call(&inst->core, function, allowed, interface) != FMU_OK) return fmi2Error

#define AFTER_INSTANTIATION (FMU_ANY_PHASE & ~FMU_INSTANTIATED)
#define BEFORE_TERMINATION (FMU_INSTANTIATED | FMU_INITIALIZATION | FMU_STEP | FMU_EVENT | FMU_CONTINUOUS_TIME)
#define RUNNING (FMU_STEP | FMU_EVENT | FMU_CONTINUOUS_TIME) /* after initialization, before termination */

/* ---- common functions ---- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    ENTER(c, "fmi2SetDebugLogging", FMU_ANY_PHASE);
    /* errors are logged whatever the settings */
    return status_of(fmu_set_debug_logging(&inst->core, "fmi2SetDebugLogging", loggingOn, nCategories, categories,
                                           FMU_LOG_ERROR));
}

static void log_refusal(const fmi2CallbackFunctions *functions, fmi2String instanceName, const char *problem,
                        fmi2String fmuGUID, int token_problem)
{
    const fmu_model *model = &fmu_model_definition;
    if (!functions->logger) return;
    if (token_problem)
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error, fmu_log_category_names[0],
                          "fmi2Instantiate: %s (got \"%s\", expected \"%s\")", problem, fmuGUID ? fmuGUID : "(null)",
                          model->instantiation_token);
    else
        functions->logger(functions->componentEnvironment, instanceName ? instanceName : "", fmi2Error,
                          fmu_log_category_names[0], "fmi2Instantiate: %s", problem);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    const fmu_model *model = &fmu_model_definition;
    instance *inst;
    const char *problem = NULL;
    int token_problem = 0;
    (void)fmuResourceLocation;
    (void)visible;

    if (!functions || !functions->allocateMemory || !functions->freeMemory) return NULL;
    if (!instanceName || !*instanceName) problem = "instanceName is missing";
    else if (fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange)
        problem = "fmuType is neither fmi2CoSimulation nor fmi2ModelExchange";
    else if (fmuType == fmi2ModelExchange && !fmu_has_model_exchange())
        problem = "fmuType is fmi2ModelExchange, but this model moves by its exact flow: it is for co-simulation only";
    else if (!fmuGUID || strcmp(fmuGUID, model->instantiation_token) != 0) {
        problem = "fmuGUID does not match this FMU's guid";
        token_problem = 1;
    }
    if (problem) {
        log_refusal(functions, instanceName, problem, fmuGUID, token_problem);
        return NULL;
    }

    inst = (instance *)functions->allocateMemory(1, sizeof(instance));
    if (!inst) return NULL;
    memset(inst, 0, sizeof *inst);
    inst->callbacks = *functions;
    /* Errors and warnings whatever loggingOn says; it turns on the trace of every call. */
    if (fmu_instance_init(&inst->core, &host, instanceName,
                          fmuType == fmi2ModelExchange ? FMU_MODEL_EXCHANGE : FMU_CO_SIMULATION,
                          FMU_LOG_ERROR | FMU_LOG_WARNING | (loggingOn ? FMU_LOG_CALLS : 0u)) != 0) {
        fmu_instance_release(&inst->core);
        functions->freeMemory(inst);
        return NULL;
    }
    fmu_log_call(&inst->core, "fmi2Instantiate: %s", instanceName);
    return inst;
}

void fmi2FreeInstance(fmi2Component c)
{
    instance *inst = (instance *)c;
    fmi2CallbackFreeMemory free_memory;
    if (!inst) return;
    fmu_log_call(&inst->core, "fmi2FreeInstance");
    free_memory = inst->callbacks.freeMemory;
    fmu_instance_release(&inst->core);
    free_memory(inst);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    ENTER(c, "fmi2SetupExperiment", FMU_INSTANTIATED);
    return status_of(fmu_setup_experiment(&inst->core, "fmi2SetupExperiment", toleranceDefined, tolerance, startTime,
                                          stopTimeDefined, stopTime));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    ENTER(c, "fmi2EnterInitializationMode", FMU_INSTANTIATED);
    fmu_enter_initialization(&inst->core);
    return fmi2OK;
}

/* Co-Simulation goes on to stepComplete, Model Exchange to Event Mode (FMI 2.0 section 3.2.3). */
fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    ENTER(c, "fmi2ExitInitializationMode", FMU_INITIALIZATION);
    return status_of(fmu_exit_initialization(&inst->core, "fmi2ExitInitializationMode",
                                             inst->core.interface == FMU_MODEL_EXCHANGE ? FMU_EVENT : FMU_STEP));
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    ENTER(c, "fmi2Terminate", RUNNING);
    fmu_set_phase(&inst->core, FMU_TERMINATED);
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    ENTER(c, "fmi2Reset", FMU_ANY_PHASE);
    fmu_reset(&inst->core);
    return fmi2OK;
}

/* ---- getting and setting values ---- */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    ENTER(c, "fmi2GetReal", AFTER_INSTANTIATION);
    return status_of(fmu_get_values(&inst->core, "fmi2GetReal", FMU_REAL, vr, nvr, value, FMU_DOUBLES, 0, nvr));
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    ENTER(c, "fmi2GetInteger", AFTER_INSTANTIATION);
    return status_of(fmu_get_values(&inst->core, "fmi2GetInteger", FMU_INTEGER, vr, nvr, value, FMU_INTS, 0, nvr));
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    ENTER(c, "fmi2GetBoolean", AFTER_INSTANTIATION);
    return status_of(fmu_get_values(&inst->core, "fmi2GetBoolean", FMU_BOOLEAN, vr, nvr, value, FMU_INTS, 0, nvr));
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    ENTER(c, "fmi2SetReal", BEFORE_TERMINATION);
    return status_of(fmu_set_values(&inst->core, "fmi2SetReal", FMU_REAL, vr, nvr, value, FMU_DOUBLES, 0, nvr));
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    ENTER(c, "fmi2SetInteger", BEFORE_TERMINATION);
    return status_of(fmu_set_values(&inst->core, "fmi2SetInteger", FMU_INTEGER, vr, nvr, value, FMU_INTS, 0, nvr));
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    ENTER(c, "fmi2SetBoolean", BEFORE_TERMINATION);
    return status_of(fmu_set_values(&inst->core, "fmi2SetBoolean", FMU_BOOLEAN, vr, nvr, value, FMU_INTS, 0, nvr));
}

/* No variable of any vesselfmu FMU is a String. */
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    ENTER(c, "fmi2GetString", AFTER_INSTANTIATION);
    return status_of(fmu_refuse_type(&inst->core, "fmi2GetString", "String", vr, nvr, value));
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    ENTER(c, "fmi2SetString", BEFORE_TERMINATION);
    return status_of(fmu_refuse_type(&inst->core, "fmi2SetString", "String", vr, nvr, value));
}

/* ---- FMU states ---- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    ENTER(c, "fmi2GetFMUstate", FMU_ANY_PHASE);
    return status_of(fmu_get_state(&inst->core, "fmi2GetFMUstate", FMUstate));
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    ENTER(c, "fmi2SetFMUstate", FMU_ANY_PHASE);
    return status_of(fmu_set_state(&inst->core, "fmi2SetFMUstate", FMUstate));
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    ENTER(c, "fmi2FreeFMUstate", FMU_ANY_PHASE);
    return status_of(fmu_free_state(&inst->core, "fmi2FreeFMUstate", FMUstate));
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    ENTER(c, "fmi2SerializedFMUstateSize", FMU_ANY_PHASE);
    return status_of(fmu_serialized_size(&inst->core, "fmi2SerializedFMUstateSize", FMUstate, size));
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    ENTER(c, "fmi2SerializeFMUstate", FMU_ANY_PHASE);
    return status_of(fmu_serialize(&inst->core, "fmi2SerializeFMUstate", FMUstate, (unsigned char *)serializedState,
                                   size));
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    ENTER(c, "fmi2DeSerializeFMUstate", FMU_ANY_PHASE);
    return status_of(fmu_deserialize(&inst->core, "fmi2DeSerializeFMUstate", (const unsigned char *)serializedState,
                                     size, FMUstate));
}

/* ---- derivatives: of first order for inputs and outputs, none directional ---- */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    ENTER(c, "fmi2GetDirectionalDerivative", FMU_ANY_PHASE);
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return status_of(fmu_error(&inst->core, "fmi2GetDirectionalDerivative",
                               "not provided (providesDirectionalDerivative=\"false\")"));
}

/* First-order hold of the inputs over the next step (canInterpolateInputs="true"); the outputs that are
 * states give their first derivative (maxOutputDerivativeOrder="1"). A model that moves by its exact flow
 * refuses both. */
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    ENTER_FOR(FMU_CO_SIMULATION, c, "fmi2SetRealInputDerivatives", FMU_INSTANTIATED | FMU_INITIALIZATION | FMU_STEP);
    return status_of(fmu_set_input_derivatives(&inst->core, "fmi2SetRealInputDerivatives", vr, nvr, order, value));
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    ENTER_FOR(FMU_CO_SIMULATION, c, "fmi2GetRealOutputDerivatives", AFTER_INSTANTIATION);
    return status_of(fmu_get_output_derivatives(&inst->core, "fmi2GetRealOutputDerivatives", vr, nvr, order, value));
}

/* ---- capabilities this FMU does not declare: refused, as the standard asks ---- */

fmi2Status fmi2CancelStep(fmi2Component c)
{
    ENTER_FOR(FMU_CO_SIMULATION, c, "fmi2CancelStep", FMU_ANY_PHASE);
    return status_of(fmu_error(&inst->core, "fmi2CancelStep",
                               "no step is pending: fmi2DoStep always completes synchronously"));
}

/* ---- stepping ---- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    ENTER_FOR(FMU_CO_SIMULATION, c, "fmi2DoStep", FMU_STEP);
    (void)noSetFMUStatePriorToCurrentPoint;
    return status_of(fmu_do_step(&inst->core, "fmi2DoStep", currentCommunicationPoint, communicationStepSize));
}

/* ---- Model Exchange ---- */

/* The phases in which the state, its derivatives and the like may be read (FMI 2.0 section 3.2.3). */
#define READABLE (FMU_INITIALIZATION | FMU_EVENT | FMU_CONTINUOUS_TIME | FMU_TERMINATED | FMU_ERROR_STATE)

fmi2Status fmi2EnterEventMode(fmi2Component c)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi2EnterEventMode", FMU_EVENT | FMU_CONTINUOUS_TIME);
    fmu_set_phase(&inst->core, FMU_EVENT);
    return fmi2OK;
}

/* The model's projection (a waypoint passed, a quaternion normalised) is its only discrete change: it has
 * no time events and no event indicators, and never asks to terminate. */
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo)
{
    int changed = 0, more = 0;
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi2NewDiscreteStates", FMU_EVENT);
    if (!eventInfo) return status_of(fmu_error(&inst->core, "fmi2NewDiscreteStates", "argument eventInfo is NULL"));
    if (fmu_update_discrete_states(&inst->core, "fmi2NewDiscreteStates", &changed, &more) != FMU_OK) return fmi2Error;
    eventInfo->newDiscreteStatesNeeded = more ? fmi2True : fmi2False;
    eventInfo->terminateSimulation = fmi2False;
    eventInfo->nominalsOfContinuousStatesChanged = fmi2False;
    eventInfo->valuesOfContinuousStatesChanged = changed ? fmi2True : fmi2False;
    eventInfo->nextEventTimeDefined = fmi2False;
    eventInfo->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi2EnterContinuousTimeMode", FMU_EVENT);
    fmu_set_phase(&inst->core, FMU_CONTINUOUS_TIME);
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation)
{
    int event = 0;
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi2CompletedIntegratorStep", FMU_CONTINUOUS_TIME);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!enterEventMode || !terminateSimulation)
        return status_of(fmu_error(&inst->core, "fmi2CompletedIntegratorStep",
                                   "argument enterEventMode or terminateSimulation is NULL"));
    if (fmu_completed_integrator_step(&inst->core, "fmi2CompletedIntegratorStep", &event) != FMU_OK) return fmi2Error;
    *enterEventMode = event ? fmi2True : fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

/* In Continuous-Time Mode, and in Event Mode as the Reference FMUs allow it (FMI 2.0's table reserves that
 * to a pure discrete-time FMU, but masters set the time of the event there). */
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi2SetTime", FMU_EVENT | FMU_CONTINUOUS_TIME);
    return status_of(fmu_set_time(&inst->core, "fmi2SetTime", time));
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi2SetContinuousStates", FMU_CONTINUOUS_TIME);
    return status_of(fmu_set_continuous_states(&inst->core, "fmi2SetContinuousStates", x, nx));
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi2GetDerivatives", READABLE);
    return status_of(fmu_get_derivatives(&inst->core, "fmi2GetDerivatives", derivatives, nx));
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi2GetEventIndicators", READABLE);
    return status_of(fmu_get_event_indicators(&inst->core, "fmi2GetEventIndicators", eventIndicators, ni));
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi2GetContinuousStates", READABLE);
    return status_of(fmu_get_continuous_states(&inst->core, "fmi2GetContinuousStates", x, nx));
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi2GetNominalsOfContinuousStates", FMU_INSTANTIATED | READABLE);
    return status_of(fmu_get_nominals(&inst->core, "fmi2GetNominalsOfContinuousStates", x_nominal, nx));
}

/* ---- status ---- */

/* FMI 2.0 section 2.1.3: a status the slave cannot give is fmi2Discard, with a log message. The
 * only statuses this FMU has are fmi2LastSuccessfulTime and fmi2Terminated: its steps are never
 * asynchronous, so fmi2DoStepStatus and fmi2PendingStatus do not exist. */
static fmi2Status not_available(instance *inst, const char *function)
{
    return status_of(fmu_warning(&inst->core, FMU_DISCARD, function,
                                 "only fmi2LastSuccessfulTime (fmi2GetRealStatus) and fmi2Terminated "
                                 "(fmi2GetBooleanStatus) are available"));
}

#define STATUS_PHASES (FMU_STEP | FMU_TERMINATED)

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    ENTER_FOR(FMU_CO_SIMULATION, c, "fmi2GetStatus", STATUS_PHASES);
    (void)s;
    (void)value;
    return not_available(inst, "fmi2GetStatus");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    ENTER_FOR(FMU_CO_SIMULATION, c, "fmi2GetRealStatus", STATUS_PHASES);
    if (!value) return status_of(fmu_error(&inst->core, "fmi2GetRealStatus", "argument value is NULL"));
    if (s != fmi2LastSuccessfulTime) return not_available(inst, "fmi2GetRealStatus");
    *value = fmu_last_successful_time(&inst->core);
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    ENTER_FOR(FMU_CO_SIMULATION, c, "fmi2GetIntegerStatus", STATUS_PHASES);
    (void)s;
    (void)value;
    return not_available(inst, "fmi2GetIntegerStatus");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    ENTER_FOR(FMU_CO_SIMULATION, c, "fmi2GetBooleanStatus", STATUS_PHASES);
    if (!value) return status_of(fmu_error(&inst->core, "fmi2GetBooleanStatus", "argument value is NULL"));
    if (s != fmi2Terminated) return not_available(inst, "fmi2GetBooleanStatus");
    /* True once the FMU has reached the stopTime given to fmi2SetupExperiment. */
    *value = fmu_reached_stop_time(&inst->core) ? fmi2True : fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    ENTER_FOR(FMU_CO_SIMULATION, c, "fmi2GetStringStatus", STATUS_PHASES);
    (void)s;
    (void)value;
    return not_available(inst, "fmi2GetStringStatus");
}

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif
