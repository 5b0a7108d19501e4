/* The FMI 2.0 co-simulation layer of every C block: instances, variables, the call sequence, FMU states.
 *
 * Written here rather than taken from elsewhere: the Reference FMUs' layer (fmi2Functions.c over cosimulation.c)
 * is tied to their model.h of hand-numbered variables and to event-mode model exchange, and nothing on PyPI or in
 * Debian offers a generic one. It mirrors the Python blocks' BlockMixin (blocks/wec_common.py): parameters are
 * range-checked at the end of initialization, only inputs can be set while stepping, the outputs with direct
 * feedthrough follow the inputs set before any read and before doStep (whatever the host reads in between), and
 * an FMU state is a copy of all of it. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "wec_model.h"

#define STATE_MAGIC "wec-fmu-c-state/1"

typedef struct StateCopy {
    State s;
    struct StateCopy *next;
} StateCopy;

/* the serialized form: a header that names the format, the model and the size, then the State's bytes */
typedef struct {
    char magic[24];
    char guid[40];
    unsigned long size;
} StateHeader;

static const char *STATUS_CATEGORY[] = {"logStatusOK", "logStatusWarning", "logStatusDiscard", "logStatusError",
                                        "logStatusFatal", "logStatusPending"};

void wec_log(Instance *m, int status, const char *format, ...) {
    char message[1024];
    va_list args;
    if (!m->callbacks.logger || (!m->logging && status == WEC_OK)) return;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    m->callbacks.logger(m->callbacks.componentEnvironment, m->name, (fmi2Status)status,
                        STATUS_CATEGORY[status], "%s", message);
}

const char *wec_instance_name(Instance *m) { return m->name; }

int wec_was_set(Instance *m, int real_index) { return m->s.set_before_init[real_index]; }

const char *wec_real_name(int real_index) {
    size_t k;
    for (k = 0; k < N_VARIABLES; k++)
        if (VARIABLES[k].type == 'r' && VARIABLES[k].index == real_index) return VARIABLES[k].name;
    return "?";
}

static const VariableInfo *variable(fmi2ValueReference vr, char type) {
    if (vr >= N_VR || VR_TABLE[vr] < 0) return NULL;
    return VARIABLES[VR_TABLE[vr]].type == type ? &VARIABLES[VR_TABLE[vr]] : NULL;
}

static void set_start_values(Instance *m) {
    int k;
    memset(&m->s, 0, sizeof m->s);
    memcpy(m->s.r, REAL_START, sizeof(double) * N_REAL);
    memcpy(m->s.i, INTEGER_START, sizeof(int) * N_INTEGER);
    memcpy(m->s.b, BOOLEAN_START, sizeof(int) * N_BOOLEAN);
    for (k = 0; k < N_STRING; k++) strncpy(m->s.s[k], STRING_START[k], WEC_STRING_MAX - 1);
}

static void follow_inputs(Instance *m) {
    m->s.pending = 0;
    model_inputs_changed(m);
}

/* ---- the functions every FMU has ---------------------------------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    (void)nCategories;
    (void)categories;
    ((Instance *)c)->logging = loggingOn;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *m;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !instanceName) return NULL;
    m = (Instance *)calloc(1, sizeof(Instance));
    if (!m) return NULL;
    m->callbacks = *functions;
    m->logging = loggingOn;
    m->name = (char *)malloc(strlen(instanceName) + 1);
    if (!m->name) {
        free(m);
        return NULL;
    }
    strcpy(m->name, instanceName);
    if (fmuType != fmi2CoSimulation) {
        wec_log(m, WEC_ERROR, "%s: %s is a co-simulation FMU only", instanceName, MODEL_NAME);
    } else if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        wec_log(m, WEC_ERROR, "%s: the GUID %s is not this FMU's (%s): the model description and the binary "
                "differ", instanceName, fmuGUID ? fmuGUID : "(none)", MODEL_GUID);
    } else {
        set_start_values(m);
        return m;
    }
    free(m->name);
    free(m);
    return NULL;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *m = (Instance *)c;
    StateCopy *k, *next;
    if (!m) return;
    for (k = m->states; k; k = next) {
        next = k->next;
        free(k);
    }
    free(m->name);
    free(m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Instance *m = (Instance *)c;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (m->s.initialized) return fmi2Error;
    m->s.start_time = m->s.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return ((Instance *)c)->s.terminated ? fmi2Error : fmi2OK; }

/* every parameter inside its physical range, as BlockMixin.check_parameters says it */
static int check_parameters(Instance *m) {
    char problems[1024] = "";
    size_t k;
    for (k = 0; k < N_VARIABLES; k++) {
        const VariableInfo *v = &VARIABLES[k];
        double x;
        size_t used = strlen(problems);
        if (v->causality != 'p' || v->type != 'r') continue;
        x = m->s.r[v->index];
        if (!isfinite(x))
            snprintf(problems + used, sizeof problems - used, "%s%s = %g %s is not a finite number",
                     used ? "; " : "", v->name, x, v->unit);
        else if (v->has_min && (x < v->min || (v->exclusive_min && x <= v->min)))
            snprintf(problems + used, sizeof problems - used, "%s%s = %g %s must be %s %g", used ? "; " : "",
                     v->name, x, v->unit, v->exclusive_min ? ">" : ">=", v->min);
        else if (v->has_max && x > v->max)
            snprintf(problems + used, sizeof problems - used, "%s%s = %g %s must be <= %g", used ? "; " : "",
                     v->name, x, v->unit, v->max);
    }
    if (!problems[0]) return WEC_OK;
    wec_log(m, WEC_ERROR, "%s: parameter out of its physical range: %s", m->name, problems);
    return WEC_ERROR;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *m = (Instance *)c;
    if (m->s.initialized) return fmi2OK;
    if (check_parameters(m) != WEC_OK || model_initialize(m) != WEC_OK) return fmi2Error;
    m->s.initialized = 1;
    m->s.pending = 0;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    ((Instance *)c)->s.terminated = 1;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    set_start_values((Instance *)c);
    return fmi2OK;
}

/* ---- variables ------------------------------------------------------------------------------------------ */

/* whether the host may set this variable now (BlockMixin._host_sets); logs why not */
static int may_set(Instance *m, const VariableInfo *v, fmi2ValueReference vr) {
    if (!v) {
        wec_log(m, WEC_ERROR, "%s: no variable of that type has the value reference %u", m->name, vr);
        return 0;
    }
    if (m->s.terminated) {
        wec_log(m, WEC_ERROR, "%s: %s set after terminate; instantiate the FMU again", m->name, v->name);
        return 0;
    }
    if (!m->s.initialized) {
        if (v->causality == 'o') {
            wec_log(m, WEC_ERROR, "%s: %s is an output and cannot be set", m->name, v->name);
            return 0;
        }
        return 1;
    }
    if (v->causality != 'i') {
        wec_log(m, WEC_ERROR, "%s: %s cannot be set after initialization (only inputs can)", m->name, v->name);
        return 0;
    }
    return 1;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Instance *m = (Instance *)c;
    size_t k;
    if (m->s.pending) follow_inputs(m);
    for (k = 0; k < nvr; k++) {
        const VariableInfo *v = variable(vr[k], 'r');
        if (!v) return fmi2Error;
        value[k] = v->causality == 'n' ? m->s.time : m->s.r[v->index];
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    Instance *m = (Instance *)c;
    size_t k;
    for (k = 0; k < nvr; k++) {
        const VariableInfo *v = variable(vr[k], 'i');
        if (!v) return fmi2Error;
        value[k] = m->s.i[v->index];
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    Instance *m = (Instance *)c;
    size_t k;
    for (k = 0; k < nvr; k++) {
        const VariableInfo *v = variable(vr[k], 'b');
        if (!v) return fmi2Error;
        value[k] = m->s.b[v->index];
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    Instance *m = (Instance *)c;
    size_t k;
    for (k = 0; k < nvr; k++) {
        const VariableInfo *v = variable(vr[k], 's');
        if (!v) return fmi2Error;
        value[k] = m->s.s[v->index];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Instance *m = (Instance *)c;
    size_t k;
    for (k = 0; k < nvr; k++)
        if (!may_set(m, variable(vr[k], 'r'), vr[k])) return fmi2Error;
    for (k = 0; k < nvr; k++) {
        const VariableInfo *v = variable(vr[k], 'r');
        m->s.r[v->index] = value[k];
        if (!m->s.initialized) m->s.set_before_init[v->index] = 1;
    }
    if (m->s.initialized) m->s.pending = 1;
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    Instance *m = (Instance *)c;
    size_t k;
    for (k = 0; k < nvr; k++)
        if (!may_set(m, variable(vr[k], 'i'), vr[k])) return fmi2Error;
    for (k = 0; k < nvr; k++) m->s.i[variable(vr[k], 'i')->index] = value[k];
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    Instance *m = (Instance *)c;
    size_t k;
    for (k = 0; k < nvr; k++)
        if (!may_set(m, variable(vr[k], 'b'), vr[k])) return fmi2Error;
    for (k = 0; k < nvr; k++) m->s.b[variable(vr[k], 'b')->index] = value[k] != 0;
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    Instance *m = (Instance *)c;
    size_t k;
    for (k = 0; k < nvr; k++) {
        const VariableInfo *v = variable(vr[k], 's');
        if (!may_set(m, v, vr[k])) return fmi2Error;
        if (!value[k] || strlen(value[k]) >= WEC_STRING_MAX) {
            wec_log(m, WEC_ERROR, "%s: %s: %s", m->name, v->name,
                    value[k] ? "longer than the C FMU takes (1023 bytes)" : "a NULL string");
            return fmi2Error;
        }
    }
    for (k = 0; k < nvr; k++) strcpy(m->s.s[variable(vr[k], 's')->index], value[k]);
    return fmi2OK;
}

/* ---- FMU states: copies of the State, serialized with a header --------------------------------------------- */

static StateCopy *live_state(Instance *m, fmi2FMUstate state) {
    StateCopy *k;
    for (k = m->states; k; k = k->next)
        if ((fmi2FMUstate)k == state) return k;
    return NULL;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *m = (Instance *)c;
    StateCopy *k = *FMUstate ? live_state(m, *FMUstate) : NULL;
    if (m->s.pending) follow_inputs(m);
    if (!k) {
        if (*FMUstate) {
            wec_log(m, WEC_ERROR, "%s: fmi2GetFMUstate into a state this instance did not hand out", m->name);
            return fmi2Error;
        }
        k = (StateCopy *)calloc(1, sizeof(StateCopy));
        if (!k) return fmi2Error;
        k->next = m->states;
        m->states = k;
    }
    k->s = m->s;
    *FMUstate = (fmi2FMUstate)k;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    Instance *m = (Instance *)c;
    StateCopy *k = live_state(m, FMUstate);
    if (!k) {
        wec_log(m, WEC_ERROR, "%s: FMU state refused: not a live state of this instance (freed, or another's)",
                m->name);
        return fmi2Error;
    }
    m->s = k->s;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *m = (Instance *)c;
    StateCopy **link;
    if (!FMUstate || !*FMUstate) return fmi2OK;
    for (link = &m->states; *link; link = &(*link)->next) {
        if ((fmi2FMUstate)*link == *FMUstate) {
            StateCopy *k = *link;
            *link = k->next;
            free(k);
            *FMUstate = NULL;
            return fmi2OK;
        }
    }
    wec_log(m, WEC_ERROR, "%s: fmi2FreeFMUstate of a state that is not live (freed already, or not this "
            "instance's)", m->name);
    return fmi2Error;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    if (!live_state((Instance *)c, FMUstate)) return fmi2Error;
    *size = sizeof(StateHeader) + sizeof(State);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    StateCopy *k = live_state((Instance *)c, FMUstate);
    StateHeader header;
    if (!k || size < sizeof header + sizeof(State)) return fmi2Error;
    memset(&header, 0, sizeof header);
    strncpy(header.magic, STATE_MAGIC, sizeof header.magic - 1);
    strncpy(header.guid, MODEL_GUID, sizeof header.guid - 1);
    header.size = sizeof(State);
    memcpy(serializedState, &header, sizeof header);
    memcpy(serializedState + sizeof header, &k->s, sizeof(State));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    Instance *m = (Instance *)c;
    StateHeader header;
    StateCopy *k;
    if (size != sizeof header + sizeof(State)) {
        wec_log(m, WEC_ERROR, "%s: FMU state refused: %lu bytes, a state of %s has %lu", m->name,
                (unsigned long)size, MODEL_NAME, (unsigned long)(sizeof header + sizeof(State)));
        return fmi2Error;
    }
    memcpy(&header, serializedState, sizeof header);
    if (strncmp(header.magic, STATE_MAGIC, sizeof header.magic) != 0 || header.size != sizeof(State) ||
        strncmp(header.guid, MODEL_GUID, sizeof header.guid - 1) != 0) {
        wec_log(m, WEC_ERROR, "%s: FMU state refused: not a %s state of %s", m->name, STATE_MAGIC, MODEL_NAME);
        return fmi2Error;
    }
    k = (StateCopy *)calloc(1, sizeof(StateCopy));
    if (!k) return fmi2Error;
    memcpy(&k->s, serializedState + sizeof header, sizeof(State));
    k->next = m->states;
    m->states = k;
    *FMUstate = (fmi2FMUstate)k;
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    wec_log((Instance *)c, WEC_ERROR, "%s: no directional derivatives (providesDirectionalDerivative is false)",
            ((Instance *)c)->name);
    return fmi2Error;
}

/* ---- co-simulation ------------------------------------------------------------------------------------------ */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr, (void)nvr, (void)order, (void)value;
    wec_log((Instance *)c, WEC_ERROR, "%s: input derivatives are not taken (canInterpolateInputs is false)",
            ((Instance *)c)->name);
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr, (void)nvr, (void)order, (void)value;
    wec_log((Instance *)c, WEC_ERROR, "%s: no output derivatives (maxOutputDerivativeOrder is 0)",
            ((Instance *)c)->name);
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *m = (Instance *)c;
    size_t k;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (m->s.terminated || !m->s.initialized) {
        wec_log(m, WEC_ERROR, "%s: doStep %s", m->name,
                m->s.terminated ? "after terminate" : "before the end of initialization");
        return fmi2Error;
    }
    if (!(communicationStepSize >= 0.0 && isfinite(communicationStepSize) && isfinite(currentCommunicationPoint))) {
        wec_log(m, WEC_ERROR, "%s: doStep from t = %g s with step %g s: the step must be finite and >= 0", m->name,
                currentCommunicationPoint, communicationStepSize);
        return fmi2Error;
    }
    for (k = 0; k < N_VARIABLES; k++) {
        const VariableInfo *v = &VARIABLES[k];
        if (v->causality == 'i' && v->type == 'r' && !isfinite(m->s.r[v->index])) {
            wec_log(m, WEC_ERROR, "%s: non-finite input at t = %g s: %s = %g", m->name, currentCommunicationPoint,
                    v->name, m->s.r[v->index]);
            return fmi2Error;
        }
    }
    if (model_check_step(m, currentCommunicationPoint, communicationStepSize) != WEC_OK) return fmi2Error;
    if (m->s.pending && !STEP_PUBLISHES_OUTPUTS) follow_inputs(m);
    if (model_step(m, currentCommunicationPoint, communicationStepSize) != WEC_OK) return fmi2Error;
    m->s.pending = 0;
    m->s.time = currentCommunicationPoint + communicationStepSize;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    (void)c;
    return fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)c;
    (void)s;
    (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = ((Instance *)c)->s.time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)c;
    (void)s;
    (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)c;
    if (s != fmi2Terminated) return fmi2Discard;
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)c;
    (void)s;
    (void)value;
    return fmi2Discard;
}
