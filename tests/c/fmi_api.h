/* The FMI 2.0 and the FMI 3.0 functions of one FMU binary (Co-Simulation and Model Exchange), found with
 * dlsym() as an importer finds them. Shared by the drivers that load the sanitizer builds
 * (fmi_sanitizer_driver.c, fmi_fuzzer.c), which call them through fmi_standard.h. */
#ifndef FMI_API_H
#define FMI_API_H

#include "fmi2Functions.h"
#include "fmi3FunctionTypes.h"

typedef struct {
    fmi2GetTypesPlatformTYPE *getTypesPlatform;
    fmi2GetVersionTYPE *getVersion;
    fmi2SetDebugLoggingTYPE *setDebugLogging;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *freeInstance;
    fmi2SetupExperimentTYPE *setupExperiment;
    fmi2EnterInitializationModeTYPE *enterInitializationMode;
    fmi2ExitInitializationModeTYPE *exitInitializationMode;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2GetRealTYPE *getReal;
    fmi2GetIntegerTYPE *getInteger;
    fmi2GetBooleanTYPE *getBoolean;
    fmi2GetStringTYPE *getString;
    fmi2SetRealTYPE *setReal;
    fmi2SetIntegerTYPE *setInteger;
    fmi2SetBooleanTYPE *setBoolean;
    fmi2SetStringTYPE *setString;
    fmi2GetFMUstateTYPE *getFMUstate;
    fmi2SetFMUstateTYPE *setFMUstate;
    fmi2FreeFMUstateTYPE *freeFMUstate;
    fmi2SerializedFMUstateSizeTYPE *serializedFMUstateSize;
    fmi2SerializeFMUstateTYPE *serializeFMUstate;
    fmi2DeSerializeFMUstateTYPE *deSerializeFMUstate;
    fmi2GetDirectionalDerivativeTYPE *getDirectionalDerivative;
    fmi2SetRealInputDerivativesTYPE *setRealInputDerivatives;
    fmi2GetRealOutputDerivativesTYPE *getRealOutputDerivatives;
    fmi2DoStepTYPE *doStep;
    fmi2CancelStepTYPE *cancelStep;
    fmi2GetStatusTYPE *getStatus;
    fmi2GetRealStatusTYPE *getRealStatus;
    fmi2GetIntegerStatusTYPE *getIntegerStatus;
    fmi2GetBooleanStatusTYPE *getBooleanStatus;
    fmi2GetStringStatusTYPE *getStringStatus;
    /* Model Exchange */
    fmi2EnterEventModeTYPE *enterEventMode;
    fmi2NewDiscreteStatesTYPE *newDiscreteStates;
    fmi2EnterContinuousTimeModeTYPE *enterContinuousTimeMode;
    fmi2CompletedIntegratorStepTYPE *completedIntegratorStep;
    fmi2SetTimeTYPE *setTime;
    fmi2SetContinuousStatesTYPE *setContinuousStates;
    fmi2GetDerivativesTYPE *getDerivatives;
    fmi2GetEventIndicatorsTYPE *getEventIndicators;
    fmi2GetContinuousStatesTYPE *getContinuousStates;
    fmi2GetNominalsOfContinuousStatesTYPE *getNominalsOfContinuousStates;
} fmi2_api;

typedef struct {
    fmi3GetVersionTYPE *getVersion;
    fmi3SetDebugLoggingTYPE *setDebugLogging;
    fmi3InstantiateModelExchangeTYPE *instantiateModelExchange;
    fmi3InstantiateCoSimulationTYPE *instantiateCoSimulation;
    fmi3InstantiateScheduledExecutionTYPE *instantiateScheduledExecution;
    fmi3FreeInstanceTYPE *freeInstance;
    fmi3EnterInitializationModeTYPE *enterInitializationMode;
    fmi3ExitInitializationModeTYPE *exitInitializationMode;
    fmi3EnterEventModeTYPE *enterEventMode;
    fmi3TerminateTYPE *terminate;
    fmi3ResetTYPE *reset;
    fmi3GetFloat64TYPE *getFloat64;
    fmi3GetInt32TYPE *getInt32;
    fmi3GetBooleanTYPE *getBoolean;
    fmi3SetFloat64TYPE *setFloat64;
    fmi3SetInt32TYPE *setInt32;
    fmi3SetBooleanTYPE *setBoolean;
    /* the types no vesselfmu variable has */
    fmi3GetFloat32TYPE *getFloat32;
    fmi3GetInt8TYPE *getInt8;
    fmi3GetUInt8TYPE *getUInt8;
    fmi3GetInt16TYPE *getInt16;
    fmi3GetUInt16TYPE *getUInt16;
    fmi3GetUInt32TYPE *getUInt32;
    fmi3GetInt64TYPE *getInt64;
    fmi3GetUInt64TYPE *getUInt64;
    fmi3GetStringTYPE *getString;
    fmi3GetBinaryTYPE *getBinary;
    fmi3GetClockTYPE *getClock;
    fmi3SetFloat32TYPE *setFloat32;
    fmi3SetInt8TYPE *setInt8;
    fmi3SetUInt8TYPE *setUInt8;
    fmi3SetInt16TYPE *setInt16;
    fmi3SetUInt16TYPE *setUInt16;
    fmi3SetUInt32TYPE *setUInt32;
    fmi3SetInt64TYPE *setInt64;
    fmi3SetUInt64TYPE *setUInt64;
    fmi3SetStringTYPE *setString;
    fmi3SetBinaryTYPE *setBinary;
    fmi3SetClockTYPE *setClock;
    fmi3GetNumberOfVariableDependenciesTYPE *getNumberOfVariableDependencies;
    fmi3GetFMUStateTYPE *getFMUState;
    fmi3SetFMUStateTYPE *setFMUState;
    fmi3FreeFMUStateTYPE *freeFMUState;
    fmi3SerializedFMUStateSizeTYPE *serializedFMUStateSize;
    fmi3SerializeFMUStateTYPE *serializeFMUState;
    fmi3DeserializeFMUStateTYPE *deserializeFMUState;
    fmi3GetDirectionalDerivativeTYPE *getDirectionalDerivative;
    fmi3GetAdjointDerivativeTYPE *getAdjointDerivative;
    fmi3EnterConfigurationModeTYPE *enterConfigurationMode;
    fmi3ExitConfigurationModeTYPE *exitConfigurationMode;
    fmi3GetIntervalDecimalTYPE *getIntervalDecimal;
    fmi3EvaluateDiscreteStatesTYPE *evaluateDiscreteStates;
    fmi3UpdateDiscreteStatesTYPE *updateDiscreteStates;
    /* Model Exchange */
    fmi3EnterContinuousTimeModeTYPE *enterContinuousTimeMode;
    fmi3CompletedIntegratorStepTYPE *completedIntegratorStep;
    fmi3SetTimeTYPE *setTime;
    fmi3SetContinuousStatesTYPE *setContinuousStates;
    fmi3GetContinuousStateDerivativesTYPE *getContinuousStateDerivatives;
    fmi3GetEventIndicatorsTYPE *getEventIndicators;
    fmi3GetContinuousStatesTYPE *getContinuousStates;
    fmi3GetNominalsOfContinuousStatesTYPE *getNominalsOfContinuousStates;
    fmi3GetNumberOfEventIndicatorsTYPE *getNumberOfEventIndicators;
    fmi3GetNumberOfContinuousStatesTYPE *getNumberOfContinuousStates;
    /* Co-Simulation */
    fmi3EnterStepModeTYPE *enterStepMode;
    fmi3GetOutputDerivativesTYPE *getOutputDerivatives;
    fmi3DoStepTYPE *doStep;
} fmi3_api;

/* Fills every member from the loaded library. Returns NULL, or the name of the first function the
 * library does not export. */
const char *fmi2_api_load(void *library, fmi2_api *api);
const char *fmi3_api_load(void *library, fmi3_api *api);

const char *fmi2_status_name(fmi2Status status);

#endif
