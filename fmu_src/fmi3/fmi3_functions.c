/* The FMI 3.0 API of every vesselfmu FMU, Co-Simulation and Model Exchange in one binary: a thin shim on the
 * version-independent core (fmu_instance.h), as fmi2/fmi2_functions.c is for FMI 2.0.
 *
 * Each function checks that its instance exists, is of the interface the function belongs to and is in a
 * state that allows it (FMI 3.0 sections 2.3, 3.2 and 4.2), converts the FMI 3.0 types and statuses into the
 * core's and names itself in every message. Arrays are variables of their own (a value reference names a
 * whole matrix, nValues counts elements); the time has value reference 0. What FMI 3.0 offers and these FMUs
 * do not (Scheduled Execution, clocks, event mode in Co-Simulation, intermediate updates, directional and
 * adjoint derivatives, structural parameters, the types Float32, Int8 to UInt64, String and Binary) is
 * refused with fmi3Error and a message. FMI 3.0 has no input derivatives. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmu_instance.h"

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

/* The core reads value references as unsigned and Int32 values as int. */
typedef char value_types_agree[sizeof(fmi3ValueReference) == sizeof(unsigned) && sizeof(fmi3Int32) == sizeof(int)
                                   ? 1 : -1];

/* An FMI 3.0 instance: the core's instance first, so that the core's callbacks find the rest. FMI 3.0 gives
 * the FMU no memory callbacks: it allocates with calloc, once, at instantiation. */
typedef struct {
    fmu_instance core;
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log_message;
} instance;

/* The states of the FMI 3.0 state machines, by the core's phase bits. After fmi3Error an FMU is Terminated
 * (FMI 3.0 section 2.3.1) but for reading, setting an FMU state or resetting. */
static const char *const phase_names[FMU_N_PHASES] = {
    "Instantiated", "Initialization Mode", "Step Mode", "Terminated", "Terminated after an error", "Event Mode",
    "Continuous-Time Mode"};

static void *allocate(fmu_instance *core, size_t count, size_t size)
{
    (void)core;
    return calloc(count, size);
}

static void release(fmu_instance *core, void *pointer)
{
    (void)core;
    free(pointer);
}

static fmi3Status status_of(fmu_status s)
{
    switch (s) {
    case FMU_OK: return fmi3OK;
    case FMU_WARNING: return fmi3Warning;
    case FMU_DISCARD: return fmi3Discard;
    default: return fmi3Error;
    }
}

static void log_line(fmu_instance *core, fmu_status status, const char *category, const char *message)
{
    const instance *inst = (const instance *)(const void *)core;
    if (inst->log_message) inst->log_message(inst->environment, status_of(status), category, message);
}

static const fmu_host host = {allocate, release, log_line, phase_names, "fmi3True or fmi3False"};

/* A function of both interfaces. */
#define ENTER(c, function, allowed)                                                        \
    instance *inst = (instance *)(c);                                                      \
    if (!inst) return fmi3Error;                                                           \
    if (fmu_check_phase(&inst->core, function, allowed) != FMU_OK) return fmi3Error

/* A function of one interface: Co-Simulation or Model Exchange. */
#define ENTER_FOR(interface, c, function, allowed)                                          \
    instance *inst = (instance *)(c);                                                      \
    if (!inst) return fmi3Error;                                                           \
    if (fmu_check_call(&inst->core, function, allowed, interface) != FMU_OK) return fmi3Error

#define RUNNING (FMU_STEP | FMU_EVENT | FMU_CONTINUOUS_TIME) /* after initialization, before termination */
#define READABLE (FMU_ANY_PHASE)
#define SETTABLE (FMU_INSTANTIATED | FMU_INITIALIZATION | RUNNING)
/* The phases in which the state, its derivatives and its nominals may be read (FMI 3.0 section 3.2). */
#define STATES_READABLE (FMU_INITIALIZATION | FMU_EVENT | FMU_CONTINUOUS_TIME | FMU_TERMINATED | FMU_ERROR_STATE)

/* A capability these FMUs do not have: fmi3Error, and a message saying so. */
static fmi3Status not_provided(instance *inst, const char *function, const char *what)
{
    return status_of(fmu_error(&inst->core, function, "not provided: %s", what));
}

/* ---- common functions ---- */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    ENTER(c, "fmi3SetDebugLogging", FMU_ANY_PHASE);
    /* FMI 3.0 section 2.3.1: logMessage is called only for the categories turned on */
    return status_of(fmu_set_debug_logging(&inst->core, "fmi3SetDebugLogging", loggingOn, nCategories, categories,
                                           FMU_LOG_NONE));
}

/* Logged whatever loggingOn says: a NULL instance must come with the reason (FMI 3.0 section 2.3.1). */
static fmi3Instance refuse_instance(fmi3String function, fmi3InstanceEnvironment environment,
                                    fmi3LogMessageCallback logMessage, const char *reason)
{
    char line[512];
    if (logMessage) {
        snprintf(line, sizeof line, "%s: %s", function, reason);
        logMessage(environment, fmi3Error, fmu_log_category_names[0], line);
    }
    return NULL;
}

static fmi3Instance instantiate(const char *function, fmu_interface interface, fmi3String instanceName,
                                fmi3String instantiationToken, fmi3Boolean loggingOn,
                                fmi3InstanceEnvironment environment, fmi3LogMessageCallback logMessage)
{
    const fmu_model *model = &fmu_model_definition;
    instance *inst;
    if (!instanceName || !*instanceName)
        return refuse_instance(function, environment, logMessage, "instanceName is missing");
    if (interface == FMU_MODEL_EXCHANGE && !fmu_has_model_exchange())
        return refuse_instance(function, environment, logMessage,
                               "this model moves by its exact flow: it is for co-simulation only");
    if (!instantiationToken || strcmp(instantiationToken, model->instantiation_token) != 0) {
        char reason[256];
        snprintf(reason, sizeof reason, "instantiationToken does not match this FMU's (got \"%.100s\", expected "
                 "\"%s\")", instantiationToken ? instantiationToken : "(null)", model->instantiation_token);
        return refuse_instance(function, environment, logMessage, reason);
    }
    if (!(inst = (instance *)calloc(1, sizeof(instance)))) return NULL;
    inst->environment = environment;
    /* With loggingOn = fmi3False the FMU must not call logMessage, until fmi3SetDebugLogging asks it to. */
    inst->log_message = logMessage;
    if (fmu_instance_init(&inst->core, &host, instanceName, interface,
                          loggingOn ? FMU_LOG_ALL : FMU_LOG_NONE) != 0) {
        fmu_instance_release(&inst->core);
        free(inst);
        return NULL;
    }
    fmu_log_call(&inst->core, "%s: %s", function, instanceName);
    return inst;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)resourcePath;
    (void)visible;
    return instantiate("fmi3InstantiateModelExchange", FMU_MODEL_EXCHANGE, instanceName, instantiationToken,
                       loggingOn, instanceEnvironment, logMessage);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    const char *function = "fmi3InstantiateCoSimulation";
    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed; /* a step never returns early */
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate; /* never called: providesIntermediateUpdate="false" */
    if (eventModeUsed)
        return refuse_instance(function, instanceEnvironment, logMessage,
                               "eventModeUsed = fmi3True, but the FMU has no Event Mode in Co-Simulation "
                               "(hasEventMode=\"false\")");
    if (nRequiredIntermediateVariables > 0)
        return refuse_instance(function, instanceEnvironment, logMessage,
                               "intermediate variables were required, but the FMU provides no intermediate update "
                               "(providesIntermediateUpdate=\"false\")");
    return instantiate(function, FMU_CO_SIMULATION, instanceName, instantiationToken, loggingOn,
                       instanceEnvironment, logMessage);
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    return refuse_instance("fmi3InstantiateScheduledExecution", instanceEnvironment, logMessage,
                           "the FMU has no Scheduled Execution, only Co-Simulation and Model Exchange");
}

void fmi3FreeInstance(fmi3Instance c)
{
    instance *inst = (instance *)c;
    if (!inst) return;
    fmu_log_call(&inst->core, "fmi3FreeInstance");
    fmu_instance_release(&inst->core);
    free(inst);
}

/* The experiment comes with the start of initialization in FMI 3.0. */
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    ENTER(c, "fmi3EnterInitializationMode", FMU_INSTANTIATED);
    if (fmu_setup_experiment(&inst->core, "fmi3EnterInitializationMode", toleranceDefined, tolerance, startTime,
                             stopTimeDefined, stopTime) != FMU_OK)
        return fmi3Error;
    fmu_enter_initialization(&inst->core);
    return fmi3OK;
}

/* Co-Simulation goes on to Step Mode (no Event Mode), Model Exchange to Event Mode. */
fmi3Status fmi3ExitInitializationMode(fmi3Instance c)
{
    ENTER(c, "fmi3ExitInitializationMode", FMU_INITIALIZATION);
    return status_of(fmu_exit_initialization(&inst->core, "fmi3ExitInitializationMode",
                                             inst->core.interface == FMU_MODEL_EXCHANGE ? FMU_EVENT : FMU_STEP));
}

/* Co-Simulation has no Event Mode here: its functions of Event Mode are refused as such. */
#define NO_EVENT_MODE "the FMU has no Event Mode in Co-Simulation (hasEventMode=\"false\")"

fmi3Status fmi3EnterEventMode(fmi3Instance c)
{
    ENTER(c, "fmi3EnterEventMode", FMU_ANY_PHASE);
    if (inst->core.interface == FMU_CO_SIMULATION) return not_provided(inst, "fmi3EnterEventMode", NO_EVENT_MODE);
    if (fmu_check_phase(&inst->core, "fmi3EnterEventMode", FMU_EVENT | FMU_CONTINUOUS_TIME) != FMU_OK)
        return fmi3Error;
    fmu_set_phase(&inst->core, FMU_EVENT);
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance c)
{
    ENTER(c, "fmi3Terminate", RUNNING);
    fmu_set_phase(&inst->core, FMU_TERMINATED);
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance c)
{
    ENTER(c, "fmi3Reset", FMU_ANY_PHASE);
    fmu_reset(&inst->core);
    return fmi3OK;
}

/* ---- getting and setting values: Float64, Int32 and Boolean ---- */

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          fmi3Float64 values[], size_t nValues)
{
    ENTER(c, "fmi3GetFloat64", READABLE);
    return status_of(fmu_get_values(&inst->core, "fmi3GetFloat64", FMU_REAL, valueReferences, nValueReferences,
                                    values, FMU_DOUBLES, 1, nValues));
}

fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Int32 values[], size_t nValues)
{
    ENTER(c, "fmi3GetInt32", READABLE);
    return status_of(fmu_get_values(&inst->core, "fmi3GetInt32", FMU_INTEGER, valueReferences, nValueReferences,
                                    values, FMU_INTS, 1, nValues));
}

fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          fmi3Boolean values[], size_t nValues)
{
    ENTER(c, "fmi3GetBoolean", READABLE);
    return status_of(fmu_get_values(&inst->core, "fmi3GetBoolean", FMU_BOOLEAN, valueReferences, nValueReferences,
                                    values, FMU_BYTES, 1, nValues));
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          const fmi3Float64 values[], size_t nValues)
{
    ENTER(c, "fmi3SetFloat64", SETTABLE);
    return status_of(fmu_set_values(&inst->core, "fmi3SetFloat64", FMU_REAL, valueReferences, nValueReferences,
                                    values, FMU_DOUBLES, 1, nValues));
}

fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Int32 values[], size_t nValues)
{
    ENTER(c, "fmi3SetInt32", SETTABLE);
    return status_of(fmu_set_values(&inst->core, "fmi3SetInt32", FMU_INTEGER, valueReferences, nValueReferences,
                                    values, FMU_INTS, 1, nValues));
}

fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                          const fmi3Boolean values[], size_t nValues)
{
    ENTER(c, "fmi3SetBoolean", SETTABLE);
    return status_of(fmu_set_values(&inst->core, "fmi3SetBoolean", FMU_BOOLEAN, valueReferences, nValueReferences,
                                    values, FMU_BYTES, 1, nValues));
}

/* ---- the types no vesselfmu variable has: every value reference is refused, by number ---- */

static fmi3Status no_variable_of(fmi3Instance c, const char *function, const char *type,
                                 const fmi3ValueReference valueReferences[], size_t nValueReferences,
                                 const void *values)
{
    ENTER(c, function, FMU_ANY_PHASE);
    return status_of(fmu_refuse_type(&inst->core, function, type, valueReferences, nValueReferences, values));
}

fmi3Status fmi3GetFloat32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float32 values[],
                          size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3GetFloat32", "Float32", vr, nvr, values);
}

fmi3Status fmi3GetInt8(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Int8 values[], size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3GetInt8", "Int8", vr, nvr, values);
}

fmi3Status fmi3GetUInt8(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt8 values[],
                        size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3GetUInt8", "UInt8", vr, nvr, values);
}

fmi3Status fmi3GetInt16(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Int16 values[],
                        size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3GetInt16", "Int16", vr, nvr, values);
}

fmi3Status fmi3GetUInt16(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt16 values[],
                         size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3GetUInt16", "UInt16", vr, nvr, values);
}

fmi3Status fmi3GetUInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt32 values[],
                         size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3GetUInt32", "UInt32", vr, nvr, values);
}

fmi3Status fmi3GetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Int64 values[],
                        size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3GetInt64", "Int64", vr, nvr, values);
}

fmi3Status fmi3GetUInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 values[],
                         size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3GetUInt64", "UInt64", vr, nvr, values);
}

fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3String values[],
                         size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3GetString", "String", vr, nvr, values);
}

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary values[], size_t nValues)
{
    (void)valueSizes;
    (void)nValues;
    return no_variable_of(c, "fmi3GetBinary", "Binary", vr, nvr, values);
}

fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[])
{
    return no_variable_of(c, "fmi3GetClock", "Clock", vr, nvr, values);
}

fmi3Status fmi3SetFloat32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float32 values[],
                          size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3SetFloat32", "Float32", vr, nvr, values);
}

fmi3Status fmi3SetInt8(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Int8 values[],
                       size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3SetInt8", "Int8", vr, nvr, values);
}

fmi3Status fmi3SetUInt8(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3UInt8 values[],
                        size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3SetUInt8", "UInt8", vr, nvr, values);
}

fmi3Status fmi3SetInt16(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Int16 values[],
                        size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3SetInt16", "Int16", vr, nvr, values);
}

fmi3Status fmi3SetUInt16(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3UInt16 values[],
                         size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3SetUInt16", "UInt16", vr, nvr, values);
}

fmi3Status fmi3SetUInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3UInt32 values[],
                         size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3SetUInt32", "UInt32", vr, nvr, values);
}

fmi3Status fmi3SetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Int64 values[],
                        size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3SetInt64", "Int64", vr, nvr, values);
}

fmi3Status fmi3SetUInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3UInt64 values[],
                         size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3SetUInt64", "UInt64", vr, nvr, values);
}

fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3String values[],
                         size_t nValues)
{
    (void)nValues;
    return no_variable_of(c, "fmi3SetString", "String", vr, nvr, values);
}

fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues)
{
    (void)valueSizes;
    (void)nValues;
    return no_variable_of(c, "fmi3SetBinary", "Binary", vr, nvr, values);
}

fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[])
{
    return no_variable_of(c, "fmi3SetClock", "Clock", vr, nvr, values);
}

/* ---- variable dependencies: in modelDescription.xml, not at run time ---- */

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    ENTER(c, "fmi3GetNumberOfVariableDependencies", FMU_ANY_PHASE);
    (void)valueReference;
    (void)nDependencies;
    return not_provided(inst, "fmi3GetNumberOfVariableDependencies",
                        "the dependencies are those the modelDescription.xml states");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies)
{
    ENTER(c, "fmi3GetVariableDependencies", FMU_ANY_PHASE);
    (void)dependent; (void)elementIndicesOfDependent; (void)independents; (void)elementIndicesOfIndependents;
    (void)dependencyKinds; (void)nDependencies;
    return not_provided(inst, "fmi3GetVariableDependencies",
                        "the dependencies are those the modelDescription.xml states");
}

/* ---- FMU states ---- */

fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *FMUState)
{
    ENTER(c, "fmi3GetFMUState", FMU_ANY_PHASE);
    return status_of(fmu_get_state(&inst->core, "fmi3GetFMUState", FMUState));
}

fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState FMUState)
{
    ENTER(c, "fmi3SetFMUState", FMU_ANY_PHASE);
    return status_of(fmu_set_state(&inst->core, "fmi3SetFMUState", FMUState));
}

fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *FMUState)
{
    ENTER(c, "fmi3FreeFMUState", FMU_ANY_PHASE);
    return status_of(fmu_free_state(&inst->core, "fmi3FreeFMUState", FMUState));
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState FMUState, size_t *size)
{
    ENTER(c, "fmi3SerializedFMUStateSize", FMU_ANY_PHASE);
    return status_of(fmu_serialized_size(&inst->core, "fmi3SerializedFMUStateSize", FMUState, size));
}

fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size)
{
    ENTER(c, "fmi3SerializeFMUState", FMU_ANY_PHASE);
    return status_of(fmu_serialize(&inst->core, "fmi3SerializeFMUState", FMUState, serializedState, size));
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState)
{
    ENTER(c, "fmi3DeserializeFMUState", FMU_ANY_PHASE);
    return status_of(fmu_deserialize(&inst->core, "fmi3DeserializeFMUState", serializedState, size, FMUState));
}

/* ---- what these FMUs do not provide ---- */

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    ENTER(c, "fmi3GetDirectionalDerivative", FMU_ANY_PHASE);
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
    (void)nSensitivity;
    return not_provided(inst, "fmi3GetDirectionalDerivative", "providesDirectionalDerivatives=\"false\"");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance c, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    ENTER(c, "fmi3GetAdjointDerivative", FMU_ANY_PHASE);
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
    (void)nSensitivity;
    return not_provided(inst, "fmi3GetAdjointDerivative", "providesAdjointDerivatives=\"false\"");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance c)
{
    ENTER(c, "fmi3EnterConfigurationMode", FMU_ANY_PHASE);
    return not_provided(inst, "fmi3EnterConfigurationMode", "the FMU has no structural parameters");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance c)
{
    ENTER(c, "fmi3ExitConfigurationMode", FMU_ANY_PHASE);
    return not_provided(inst, "fmi3ExitConfigurationMode", "the FMU has no structural parameters");
}

/* Clocks: the FMU has none, so every clock value reference is unknown. */
static fmi3Status no_clock(fmi3Instance c, const char *function, const fmi3ValueReference vr[], size_t nvr)
{
    return no_variable_of(c, function, "Clock", vr, nvr, vr);
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[])
{
    (void)intervals;
    (void)qualifiers;
    return no_clock(c, "fmi3GetIntervalDecimal", vr, nvr);
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
{
    (void)counters;
    (void)resolutions;
    (void)qualifiers;
    return no_clock(c, "fmi3GetIntervalFraction", vr, nvr);
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 shifts[])
{
    (void)shifts;
    return no_clock(c, "fmi3GetShiftDecimal", vr, nvr);
}

fmi3Status fmi3GetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[])
{
    (void)counters;
    (void)resolutions;
    return no_clock(c, "fmi3GetShiftFraction", vr, nvr);
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[])
{
    (void)intervals;
    return no_clock(c, "fmi3SetIntervalDecimal", vr, nvr);
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    (void)counters;
    (void)resolutions;
    return no_clock(c, "fmi3SetIntervalFraction", vr, nvr);
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 shifts[])
{
    (void)shifts;
    return no_clock(c, "fmi3SetShiftDecimal", vr, nvr);
}

fmi3Status fmi3SetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    (void)counters;
    (void)resolutions;
    return no_clock(c, "fmi3SetShiftFraction", vr, nvr);
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c)
{
    ENTER(c, "fmi3EvaluateDiscreteStates", FMU_ANY_PHASE);
    return not_provided(inst, "fmi3EvaluateDiscreteStates", "providesEvaluateDiscreteStates=\"false\"");
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference clockReference, fmi3Float64 activationTime)
{
    ENTER(c, "fmi3ActivateModelPartition", FMU_ANY_PHASE);
    (void)clockReference;
    (void)activationTime;
    return not_provided(inst, "fmi3ActivateModelPartition", "the FMU has no Scheduled Execution");
}

/* ---- Model Exchange ---- */

/* The model's projection (a waypoint passed, a quaternion normalised) is its only discrete change, a step
 * event of fmi3CompletedIntegratorStep: no time events, no event indicators, no request to terminate. */
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime)
{
    const char *function = "fmi3UpdateDiscreteStates";
    int changed = 0, more = 0;
    ENTER(c, function, FMU_ANY_PHASE);
    if (inst->core.interface == FMU_CO_SIMULATION) return not_provided(inst, function, NO_EVENT_MODE);
    if (fmu_check_phase(&inst->core, function, FMU_EVENT) != FMU_OK) return fmi3Error;
    if (!discreteStatesNeedUpdate || !terminateSimulation || !nominalsOfContinuousStatesChanged ||
        !valuesOfContinuousStatesChanged || !nextEventTimeDefined || !nextEventTime)
        return status_of(fmu_error(&inst->core, function, "an output argument is NULL"));
    if (fmu_update_discrete_states(&inst->core, function, &changed, &more) != FMU_OK) return fmi3Error;
    *discreteStatesNeedUpdate = more != 0;
    *terminateSimulation = fmi3False;
    *nominalsOfContinuousStatesChanged = fmi3False;
    *valuesOfContinuousStatesChanged = changed != 0;
    *nextEventTimeDefined = fmi3False;
    *nextEventTime = 0.0;
    return fmi3OK;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi3EnterContinuousTimeMode", FMU_EVENT);
    fmu_set_phase(&inst->core, FMU_CONTINUOUS_TIME);
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    const char *function = "fmi3CompletedIntegratorStep";
    int event = 0;
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, function, FMU_CONTINUOUS_TIME);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!enterEventMode || !terminateSimulation)
        return status_of(fmu_error(&inst->core, function, "argument enterEventMode or terminateSimulation is NULL"));
    if (fmu_completed_integrator_step(&inst->core, function, &event) != FMU_OK) return fmi3Error;
    *enterEventMode = event != 0;
    *terminateSimulation = fmi3False;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 time)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi3SetTime", FMU_EVENT | FMU_CONTINUOUS_TIME);
    return status_of(fmu_set_time(&inst->core, "fmi3SetTime", time));
}

fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 continuousStates[], size_t nContinuousStates)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi3SetContinuousStates", FMU_CONTINUOUS_TIME);
    return status_of(fmu_set_continuous_states(&inst->core, "fmi3SetContinuousStates", continuousStates,
                                               nContinuousStates));
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 derivatives[], size_t nContinuousStates)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi3GetContinuousStateDerivatives", STATES_READABLE);
    return status_of(fmu_get_derivatives(&inst->core, "fmi3GetContinuousStateDerivatives", derivatives,
                                         nContinuousStates));
}

fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 eventIndicators[], size_t nEventIndicators)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi3GetEventIndicators", STATES_READABLE);
    return status_of(fmu_get_event_indicators(&inst->core, "fmi3GetEventIndicators", eventIndicators,
                                              nEventIndicators));
}

fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 continuousStates[], size_t nContinuousStates)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi3GetContinuousStates", STATES_READABLE);
    return status_of(fmu_get_continuous_states(&inst->core, "fmi3GetContinuousStates", continuousStates,
                                               nContinuousStates));
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 nominals[], size_t nContinuousStates)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi3GetNominalsOfContinuousStates", FMU_INSTANTIATED | STATES_READABLE);
    return status_of(fmu_get_nominals(&inst->core, "fmi3GetNominalsOfContinuousStates", nominals, nContinuousStates));
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *nEventIndicators)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi3GetNumberOfEventIndicators", FMU_ANY_PHASE);
    if (!nEventIndicators)
        return status_of(fmu_error(&inst->core, "fmi3GetNumberOfEventIndicators", "argument nEventIndicators is NULL"));
    *nEventIndicators = 0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *nContinuousStates)
{
    ENTER_FOR(FMU_MODEL_EXCHANGE, c, "fmi3GetNumberOfContinuousStates", FMU_ANY_PHASE);
    if (!nContinuousStates)
        return status_of(fmu_error(&inst->core, "fmi3GetNumberOfContinuousStates",
                                   "argument nContinuousStates is NULL"));
    *nContinuousStates = fmu_n_continuous_states(&inst->core);
    return fmi3OK;
}

/* ---- Co-Simulation ---- */

/* Step Mode follows initialization directly: without Event Mode there is nothing to leave. */
fmi3Status fmi3EnterStepMode(fmi3Instance c)
{
    ENTER_FOR(FMU_CO_SIMULATION, c, "fmi3EnterStepMode", FMU_ANY_PHASE);
    return not_provided(inst, "fmi3EnterStepMode", NO_EVENT_MODE ": it is in Step Mode from "
                        "fmi3ExitInitializationMode on");
}

/* The outputs that are states give their first derivative (maxOutputDerivativeOrder="1"): scalars, one value
 * each. */
fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues)
{
    const char *function = "fmi3GetOutputDerivatives";
    ENTER_FOR(FMU_CO_SIMULATION, c, function, FMU_INITIALIZATION | FMU_STEP | FMU_TERMINATED | FMU_ERROR_STATE);
    if (nValues != nValueReferences)
        return status_of(fmu_error(&inst->core, function, "nValues = %lu, but the %lu outputs named take %lu values",
                                   (unsigned long)nValues, (unsigned long)nValueReferences,
                                   (unsigned long)nValueReferences));
    return status_of(fmu_get_output_derivatives(&inst->core, function, valueReferences, nValueReferences, orders,
                                                values));
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 currentCommunicationPoint, fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean *eventHandlingNeeded,
                      fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    const char *function = "fmi3DoStep";
    fmu_status status;
    ENTER_FOR(FMU_CO_SIMULATION, c, function, FMU_STEP);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!eventHandlingNeeded || !terminateSimulation || !earlyReturn || !lastSuccessfulTime)
        return status_of(fmu_error(&inst->core, function, "an output argument is NULL"));
    status = fmu_do_step(&inst->core, function, currentCommunicationPoint, communicationStepSize);
    /* A step always completes or fails whole: no event to handle, no early return, no request to stop. */
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = fmu_last_successful_time(&inst->core);
    return status_of(status);
}

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif
