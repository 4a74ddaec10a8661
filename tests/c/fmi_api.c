#define _POSIX_C_SOURCE 200809L

#include "fmi_api.h"

#include <dlfcn.h>
#include <stddef.h>
#include <string.h>

#define MEMBER(field, name) {name, offsetof(fmi2_api, field)}

static const struct {
    const char *name;
    size_t offset;
} functions[] = {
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

const char *fmi2_api_load(void *library, fmi2_api *api)
{
    size_t i;
    for (i = 0; i < sizeof functions / sizeof functions[0]; i++) {
        void *symbol = dlsym(library, functions[i].name);
        if (!symbol) return functions[i].name;
        /* ISO C has no conversion from void * to a function pointer; POSIX guarantees the bytes
         * (and that both have the size of a void *, which every member of fmi2_api has). */
        memcpy((char *)api + functions[i].offset, &symbol, sizeof symbol);
    }
    return NULL;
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
