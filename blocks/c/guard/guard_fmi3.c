/* The guard's FMI 3.0 layer: the functions it guards; guard_forwards.h (generated from fmpy's fmi3FunctionTypes.h)
   holds the inner library's table and forwards every other function to it. */
#include <math.h>
#include <stdlib.h>

#include "fmi3Functions.h"
#include "state_guard.h"

#define G(c) ((Guarded *)(c))

#include "guard_forwards.h"

static void report(const Guarded *g, const char *message) {
    fmi3LogMessageCallback logger = (fmi3LogMessageCallback)g->host_logger;
    if (logger) logger((fmi3InstanceEnvironment)g->host_environment, fmi3Error, "logStatusError", message);
}

static int get(void *c, void **s) { return inner.fmi3GetFMUState(c, (fmi3FMUState *)s); }
static int set(void *c, void *s) { return inner.fmi3SetFMUState(c, (fmi3FMUState)s); }
static int free_state(void *c, void **s) { return inner.fmi3FreeFMUState(c, (fmi3FMUState *)s); }
static int size(void *c, void *s, size_t *n) { return inner.fmi3SerializedFMUStateSize(c, (fmi3FMUState)s, n); }
static int serialize(void *c, void *s, char *b, size_t n) {
    return inner.fmi3SerializeFMUState(c, (fmi3FMUState)s, (fmi3Byte *)b, n);
}
static int deserialize(void *c, const char *b, size_t n, void **s) {
    return inner.fmi3DeserializeFMUState(c, (const fmi3Byte *)b, n, (fmi3FMUState *)s);
}
static const StateFunctions STATES = {get, set, free_state, size, serialize, deserialize};

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    void *component;
    Guarded *g;
    if (load_inner((void *)fmi3InstantiateCoSimulation) != 0 || !inner.fmi3InstantiateCoSimulation) {
        if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError", guard_load_error());
        return NULL;
    }
    component = inner.fmi3InstantiateCoSimulation(instanceName, instantiationToken, resourcePath, visible, loggingOn,
                                                  eventModeUsed, earlyReturnAllowed, requiredIntermediateVariables,
                                                  nRequiredIntermediateVariables, instanceEnvironment, logMessage,
                                                  intermediateUpdate);
    if (!component) return NULL;
    g = guard_new(component, instanceName, instantiationToken, report, (void *)logMessage, instanceEnvironment);
    if (!g) inner.fmi3FreeInstance(component);
    return g;
}

/* the Python FMUs are co-simulation FMUs only */
fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)instanceName, (void)instantiationToken, (void)resourcePath, (void)visible, (void)loggingOn;
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError", "a co-simulation FMU only");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)clockUpdate, (void)lockPreemption, (void)unlockPreemption;
    return fmi3InstantiateModelExchange(instanceName, instantiationToken, resourcePath, visible, loggingOn,
                                        instanceEnvironment, logMessage);
}

void fmi3FreeInstance(fmi3Instance instance) {
    if (!instance) return;
    inner.fmi3FreeInstance(G(instance)->component);
    guard_free(G(instance));
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    fmi3Status status;
    if (!instance) return fmi3Error;
    status = inner.fmi3EnterInitializationMode(G(instance)->component, toleranceDefined, tolerance, startTime,
                                               stopTimeDefined, stopTime);
    if (status <= fmi3Warning) guard_stepped(G(instance), startTime);
    return status;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    if (!instance) return fmi3Error;
    guard_stepped(G(instance), NAN);
    return inner.fmi3Reset(G(instance)->component);
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    fmi3Status status;
    if (!instance || guard_check_time(G(instance), currentCommunicationPoint) != GUARD_OK) return fmi3Error;
    status = inner.fmi3DoStep(G(instance)->component, currentCommunicationPoint, communicationStepSize,
                              noSetFMUStatePriorToCurrentPoint, eventHandlingNeeded, terminateSimulation, earlyReturn,
                              lastSuccessfulTime);
    if (status == fmi3OK && earlyReturn && *earlyReturn && lastSuccessfulTime)
        guard_stepped(G(instance), *lastSuccessfulTime);
    else
        guard_stepped(G(instance), status == fmi3OK ? currentCommunicationPoint + communicationStepSize : NAN);
    return status;
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    return instance && FMUState ? (fmi3Status)guard_get_state(G(instance), &STATES, FMUState) : fmi3Error;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    return instance ? (fmi3Status)guard_set_state(G(instance), &STATES, FMUState) : fmi3Error;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    return instance ? (fmi3Status)guard_free_state(G(instance), &STATES, FMUState) : fmi3Error;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size) {
    return instance && size ? (fmi3Status)guard_state_size(G(instance), &STATES, FMUState, size) : fmi3Error;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size) {
    return instance && serializedState
               ? (fmi3Status)guard_serialize_state(G(instance), &STATES, FMUState, (char *)serializedState, size)
               : fmi3Error;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    return instance && FMUState ? (fmi3Status)guard_deserialize_state(G(instance), &STATES,
                                                                      (const char *)serializedState, size, FMUState)
                                : fmi3Error;
}
