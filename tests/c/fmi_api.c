#define _POSIX_C_SOURCE 200809L

#include "fmi_api.h"

#include <dlfcn.h>
#include <stddef.h>
#include <string.h>

#define MEMBER(field, name) {name, offsetof(fmi2_api, field)}
#define MEMBER3(field, name) {name, offsetof(fmi3_api, field)}

typedef struct {
    const char *name;
    size_t offset;
} member;

static const member functions[] = {
    MEMBER(getTypesPlatform, "fmi2GetTypesPlatform"),
    MEMBER(getVersion, "fmi2GetVersion"),
    MEMBER(setDebugLogging, "fmi2SetDebugLogging"),
    MEMBER(instantiate, "fmi2Instantiate"),
    MEMBER(freeInstance, "fmi2FreeInstance"),
    MEMBER(setupExperiment, "fmi2SetupExperiment"),
    MEMBER(enterInitializationMode, "fmi2EnterInitializationMode"),
    MEMBER(exitInitializationMode, "fmi2ExitInitializationMode"),
    MEMBER(terminate, "fmi2Terminate"),
    MEMBER(reset, "fmi2Reset"),
    MEMBER(getReal, "fmi2GetReal"),
    MEMBER(getInteger, "fmi2GetInteger"),
    MEMBER(getBoolean, "fmi2GetBoolean"),
    MEMBER(getString, "fmi2GetString"),
    MEMBER(setReal, "fmi2SetReal"),
    MEMBER(setInteger, "fmi2SetInteger"),
    MEMBER(setBoolean, "fmi2SetBoolean"),
    MEMBER(setString, "fmi2SetString"),
    MEMBER(getFMUstate, "fmi2GetFMUstate"),
    MEMBER(setFMUstate, "fmi2SetFMUstate"),
    MEMBER(freeFMUstate, "fmi2FreeFMUstate"),
    MEMBER(serializedFMUstateSize, "fmi2SerializedFMUstateSize"),
    MEMBER(serializeFMUstate, "fmi2SerializeFMUstate"),
    MEMBER(deSerializeFMUstate, "fmi2DeSerializeFMUstate"),
    MEMBER(getDirectionalDerivative, "fmi2GetDirectionalDerivative"),
    MEMBER(setRealInputDerivatives, "fmi2SetRealInputDerivatives"),
    MEMBER(getRealOutputDerivatives, "fmi2GetRealOutputDerivatives"),
    MEMBER(doStep, "fmi2DoStep"),
    MEMBER(cancelStep, "fmi2CancelStep"),
    MEMBER(getStatus, "fmi2GetStatus"),
    MEMBER(getRealStatus, "fmi2GetRealStatus"),
    MEMBER(getIntegerStatus, "fmi2GetIntegerStatus"),
    MEMBER(getBooleanStatus, "fmi2GetBooleanStatus"),
    MEMBER(getStringStatus, "fmi2GetStringStatus"),
    MEMBER(enterEventMode, "fmi2EnterEventMode"),
    MEMBER(newDiscreteStates, "fmi2NewDiscreteStates"),
    MEMBER(enterContinuousTimeMode, "fmi2EnterContinuousTimeMode"),
    MEMBER(completedIntegratorStep, "fmi2CompletedIntegratorStep"),
    MEMBER(setTime, "fmi2SetTime"),
    MEMBER(setContinuousStates, "fmi2SetContinuousStates"),
    MEMBER(getDerivatives, "fmi2GetDerivatives"),
    MEMBER(getEventIndicators, "fmi2GetEventIndicators"),
    MEMBER(getContinuousStates, "fmi2GetContinuousStates"),
    MEMBER(getNominalsOfContinuousStates, "fmi2GetNominalsOfContinuousStates"),
};

static const member fmi3_functions[] = {
    MEMBER3(getVersion, "fmi3GetVersion"),
    MEMBER3(setDebugLogging, "fmi3SetDebugLogging"),
    MEMBER3(instantiateModelExchange, "fmi3InstantiateModelExchange"),
    MEMBER3(instantiateCoSimulation, "fmi3InstantiateCoSimulation"),
    MEMBER3(instantiateScheduledExecution, "fmi3InstantiateScheduledExecution"),
    MEMBER3(freeInstance, "fmi3FreeInstance"),
    MEMBER3(enterInitializationMode, "fmi3EnterInitializationMode"),
    MEMBER3(exitInitializationMode, "fmi3ExitInitializationMode"),
    MEMBER3(enterEventMode, "fmi3EnterEventMode"),
    MEMBER3(terminate, "fmi3Terminate"),
    MEMBER3(reset, "fmi3Reset"),
    MEMBER3(getFloat64, "fmi3GetFloat64"),
    MEMBER3(getInt32, "fmi3GetInt32"),
    MEMBER3(getBoolean, "fmi3GetBoolean"),
    MEMBER3(setFloat64, "fmi3SetFloat64"),
    MEMBER3(setInt32, "fmi3SetInt32"),
    MEMBER3(setBoolean, "fmi3SetBoolean"),
    MEMBER3(getFloat32, "fmi3GetFloat32"),
    MEMBER3(getInt8, "fmi3GetInt8"),
    MEMBER3(getUInt8, "fmi3GetUInt8"),
    MEMBER3(getInt16, "fmi3GetInt16"),
    MEMBER3(getUInt16, "fmi3GetUInt16"),
    MEMBER3(getUInt32, "fmi3GetUInt32"),
    MEMBER3(getInt64, "fmi3GetInt64"),
    MEMBER3(getUInt64, "fmi3GetUInt64"),
    MEMBER3(getString, "fmi3GetString"),
    MEMBER3(getBinary, "fmi3GetBinary"),
    MEMBER3(getClock, "fmi3GetClock"),
    MEMBER3(setFloat32, "fmi3SetFloat32"),
    MEMBER3(setInt8, "fmi3SetInt8"),
    MEMBER3(setUInt8, "fmi3SetUInt8"),
    MEMBER3(setInt16, "fmi3SetInt16"),
    MEMBER3(setUInt16, "fmi3SetUInt16"),
    MEMBER3(setUInt32, "fmi3SetUInt32"),
    MEMBER3(setInt64, "fmi3SetInt64"),
    MEMBER3(setUInt64, "fmi3SetUInt64"),
    MEMBER3(setString, "fmi3SetString"),
    MEMBER3(setBinary, "fmi3SetBinary"),
    MEMBER3(setClock, "fmi3SetClock"),
    MEMBER3(getNumberOfVariableDependencies, "fmi3GetNumberOfVariableDependencies"),
    MEMBER3(getFMUState, "fmi3GetFMUState"),
    MEMBER3(setFMUState, "fmi3SetFMUState"),
    MEMBER3(freeFMUState, "fmi3FreeFMUState"),
    MEMBER3(serializedFMUStateSize, "fmi3SerializedFMUStateSize"),
    MEMBER3(serializeFMUState, "fmi3SerializeFMUState"),
    MEMBER3(deserializeFMUState, "fmi3DeserializeFMUState"),
    MEMBER3(getDirectionalDerivative, "fmi3GetDirectionalDerivative"),
    MEMBER3(getAdjointDerivative, "fmi3GetAdjointDerivative"),
    MEMBER3(enterConfigurationMode, "fmi3EnterConfigurationMode"),
    MEMBER3(exitConfigurationMode, "fmi3ExitConfigurationMode"),
    MEMBER3(getIntervalDecimal, "fmi3GetIntervalDecimal"),
    MEMBER3(evaluateDiscreteStates, "fmi3EvaluateDiscreteStates"),
    MEMBER3(updateDiscreteStates, "fmi3UpdateDiscreteStates"),
    MEMBER3(enterContinuousTimeMode, "fmi3EnterContinuousTimeMode"),
    MEMBER3(completedIntegratorStep, "fmi3CompletedIntegratorStep"),
    MEMBER3(setTime, "fmi3SetTime"),
    MEMBER3(setContinuousStates, "fmi3SetContinuousStates"),
    MEMBER3(getContinuousStateDerivatives, "fmi3GetContinuousStateDerivatives"),
    MEMBER3(getEventIndicators, "fmi3GetEventIndicators"),
    MEMBER3(getContinuousStates, "fmi3GetContinuousStates"),
    MEMBER3(getNominalsOfContinuousStates, "fmi3GetNominalsOfContinuousStates"),
    MEMBER3(getNumberOfEventIndicators, "fmi3GetNumberOfEventIndicators"),
    MEMBER3(getNumberOfContinuousStates, "fmi3GetNumberOfContinuousStates"),
    MEMBER3(enterStepMode, "fmi3EnterStepMode"),
    MEMBER3(getOutputDerivatives, "fmi3GetOutputDerivatives"),
    MEMBER3(doStep, "fmi3DoStep"),
};

static const char *load(void *library, void *api, const member *members, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        void *symbol = dlsym(library, members[i].name);
        if (!symbol) return members[i].name;
        /* ISO C has no conversion from void * to a function pointer; POSIX guarantees the bytes
         * (and that both have the size of a void *, which every member of fmi2_api and fmi3_api has). */
        memcpy((char *)api + members[i].offset, &symbol, sizeof symbol);
    }
    return NULL;
}

const char *fmi2_api_load(void *library, fmi2_api *api)
{
    return load(library, api, functions, sizeof functions / sizeof functions[0]);
}

const char *fmi3_api_load(void *library, fmi3_api *api)
{
    return load(library, api, fmi3_functions, sizeof fmi3_functions / sizeof fmi3_functions[0]);
}

const char *fmi2_status_name(fmi2Status status)
{
    switch (status) {
    case fmi2OK: return "fmi2OK";
    case fmi2Warning: return "fmi2Warning";
    case fmi2Discard: return "fmi2Discard";
    case fmi2Error: return "fmi2Error";
    case fmi2Fatal: return "fmi2Fatal";
    case fmi2Pending: return "fmi2Pending";
    default: return "(not an fmi2Status)";
    }
}
