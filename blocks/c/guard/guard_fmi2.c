/* The guard's FMI 2.0 layer: the functions it guards; guard_forwards.h (generated from fmpy's fmi2FunctionTypes.h)
   holds the inner library's table and forwards every other function to it. */
#include <math.h>
#include <stdlib.h>

#include "fmi2Functions.h"
#include "state_guard.h"

#define G(c) ((Guarded *)(c))

#include "guard_forwards.h"

/* the message as the logger's format, its % doubled (as the C FMUs' layer does, for hosts that read no variadic
   arguments) */
static void report(const Guarded *g, const char *message) {
    fmi2CallbackLogger logger = (fmi2CallbackLogger)g->host_logger;
    char format[2 * 1024 + 1];
    size_t n = 0;
    if (!logger) return;
    for (const char *c = message; *c && n + 2 < sizeof format; c++) {
        if (*c == '%') format[n++] = '%';
        format[n++] = *c;
    }
    format[n] = '\0';
    logger((fmi2ComponentEnvironment)g->host_environment, g->name, fmi2Error, "logStatusError", format);
}

static int get(void *c, void **s) { return inner.fmi2GetFMUstate(c, (fmi2FMUstate *)s); }
static int set(void *c, void *s) { return inner.fmi2SetFMUstate(c, (fmi2FMUstate)s); }
static int free_state(void *c, void **s) { return inner.fmi2FreeFMUstate(c, (fmi2FMUstate *)s); }
static int size(void *c, void *s, size_t *n) { return inner.fmi2SerializedFMUstateSize(c, (fmi2FMUstate)s, n); }
static int serialize(void *c, void *s, char *b, size_t n) { return inner.fmi2SerializeFMUstate(c, (fmi2FMUstate)s, b, n); }
static int deserialize(void *c, const char *b, size_t n, void **s) {
    return inner.fmi2DeSerializeFMUstate(c, b, n, (fmi2FMUstate *)s);
}
static const StateFunctions STATES = {get, set, free_state, size, serialize, deserialize};

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    void *component;
    Guarded *g;
    if (load_inner((void *)fmi2Instantiate) != 0 || !inner.fmi2Instantiate) {
        if (functions && functions->logger)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                              "the FMU's Python layer did not load: %s", guard_load_error());
        return NULL;
    }
    component = inner.fmi2Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, functions, visible,
                                      loggingOn);
    if (!component) return NULL;
    g = guard_new(component, instanceName, fmuGUID, report, functions ? (void *)functions->logger : NULL,
                  functions ? functions->componentEnvironment : NULL);
    if (!g) inner.fmi2FreeInstance(component);
    return g;
}

void fmi2FreeInstance(fmi2Component c) {
    if (!c) return;
    inner.fmi2FreeInstance(G(c)->component);
    guard_free(G(c));
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    fmi2Status status;
    if (!c) return fmi2Error;
    status = inner.fmi2SetupExperiment(G(c)->component, toleranceDefined, tolerance, startTime, stopTimeDefined,
                                       stopTime);
    if (status <= fmi2Warning) guard_stepped(G(c), startTime);
    return status;
}

fmi2Status fmi2Reset(fmi2Component c) {
    if (!c) return fmi2Error;
    guard_stepped(G(c), NAN);
    return inner.fmi2Reset(G(c)->component);
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    fmi2Status status;
    if (!c || guard_check_time(G(c), currentCommunicationPoint) != GUARD_OK) return fmi2Error;
    status = inner.fmi2DoStep(G(c)->component, currentCommunicationPoint, communicationStepSize,
                              noSetFMUStatePriorToCurrentPoint);
    guard_stepped(G(c), status == fmi2OK ? currentCommunicationPoint + communicationStepSize : NAN);
    return status;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    return c && FMUstate ? (fmi2Status)guard_get_state(G(c), &STATES, FMUstate) : fmi2Error;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    return c ? (fmi2Status)guard_set_state(G(c), &STATES, FMUstate) : fmi2Error;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    return c ? (fmi2Status)guard_free_state(G(c), &STATES, FMUstate) : fmi2Error;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    return c && size ? (fmi2Status)guard_state_size(G(c), &STATES, FMUstate, size) : fmi2Error;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    return c && serializedState ? (fmi2Status)guard_serialize_state(G(c), &STATES, FMUstate, serializedState, size)
                                : fmi2Error;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    return c && FMUstate ? (fmi2Status)guard_deserialize_state(G(c), &STATES, serializedState, size, FMUstate)
                         : fmi2Error;
}
