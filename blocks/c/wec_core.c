/* The core every C block's FMI layer runs on, whatever the FMI version: instances, variables, the call sequence,
 * FMU states. wec_fmi2.c and wec_fmi3.c are the FMI 2.0 and 3.0 functions over it.
 *
 * Written here rather than taken from elsewhere: the Reference FMUs' layer (fmi2Functions.c, fmi3Functions.c over
 * cosimulation.c) is tied to their model.h of hand-numbered variables and to event-mode model exchange, and nothing
 * on PyPI or in Debian offers a generic one. It mirrors the Python blocks' BlockMixin (blocks/wec_common.py):
 * parameters are range-checked at the end of initialization, only inputs can be set while stepping, the outputs with
 * direct feedthrough follow the inputs set before any read and before doStep (whatever the host reads in between),
 * and an FMU state is a copy of all of it. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "checksum.h"
#include "step_time.h"
#include "wec_model.h"

#define STATE_MAGIC "wec-fmu-c-state/1"

typedef struct StateCopy {
    State s;
    struct StateCopy *next;
} StateCopy;

/* the serialized form: a header that names the format, the model, the size and the checksum, then the State's bytes */
typedef struct {
    char magic[24];
    char guid[40];
    unsigned long size;
    uint64_t checksum;
} StateHeader;

static const char *STATUS_CATEGORY[] = {"logStatusOK", "logStatusWarning", "logStatusDiscard", "logStatusError",
                                        "logStatusFatal"};

void wec_log(Instance *m, int status, const char *format, ...) {
    char message[1200];
    va_list args;
    if (!m->logger || (!m->logging && status == WEC_OK)) return;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    m->logger(m, status, STATUS_CATEGORY[status], message);
}

const char *wec_instance_name(Instance *m) { return m->name; }

int wec_was_set(Instance *m, int real_index) { return m->s.set_before_init[real_index]; }

const char *wec_real_name(int real_index) {
    size_t k;
    for (k = 0; k < N_VARIABLES; k++)
        if (VARIABLES[k].type == 'r' && VARIABLES[k].index == real_index) return VARIABLES[k].name;
    return "?";
}

static const VariableInfo *variable(unsigned int vr, char type) {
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
#ifdef MODEL_HAS_FEEDTHROUGH
    model_inputs_changed(m);
#endif
}

/* ---- instances ---- */

Instance *wec_instantiate(const char *name, const char *guid, int logging, WecLogger logger, void *host_logger,
                          void *environment) {
    Instance *m;
    if (!name) return NULL;
    m = (Instance *)calloc(1, sizeof(Instance));
    if (!m) return NULL;
    m->logger = logger, m->host_logger = host_logger, m->environment = environment, m->logging = logging;
    m->name = (char *)malloc(strlen(name) + 1);
    if (!m->name) {
        free(m);
        return NULL;
    }
    strcpy(m->name, name);
    if (!guid || strcmp(guid, MODEL_GUID) != 0) {
        wec_log(m, WEC_ERROR, "%s: the GUID or token %s is not this FMU's (%s): the model description and the binary "
                "differ", name, guid ? guid : "(none)", MODEL_GUID);
        free(m->name);
        free(m);
        return NULL;
    }
    set_start_values(m);
    return m;
}

void wec_free(Instance *m) {
    StateCopy *k, *next;
    if (!m) return;
    for (k = (StateCopy *)m->states; k; k = next) {
        next = k->next;
        free(k);
    }
    free(m->name);
    free(m);
}

void wec_reset(Instance *m) { set_start_values(m); }

int wec_setup(Instance *m, double start_time) {
    if (m->s.initialized || m->s.terminated) return WEC_ERROR;
    m->s.start_time = m->s.time = start_time;
    return WEC_OK;
}

/* every parameter inside its physical range, as BlockMixin.check_parameters says it */
static int check_parameters(Instance *m) {
    char problems[1024] = "";
    size_t k;
    for (k = 0; k < N_VARIABLES; k++) {
        const VariableInfo *v = &VARIABLES[k];
        double x;
        size_t used = strlen(problems);
        if (v->causality != 'p' || (v->type != 'r' && v->type != 'i')) continue;
        x = v->type == 'r' ? m->s.r[v->index] : (double)m->s.i[v->index];
        if (!isfinite(x))
            snprintf(problems + used, sizeof problems - used, "%s%s = %g %s is not a finite number",
                     used ? "; " : "", v->name, x, v->unit);
        else if (v->has_min && (x < v->min || (v->exclusive_min && x <= v->min)))
            snprintf(problems + used, sizeof problems - used, "%s%s = %g %s must be %s %g", used ? "; " : "",
                     v->name, x, v->type == 'i' ? "(a whole number)" : v->unit, v->exclusive_min ? ">" : ">=", v->min);
        else if (v->has_max && x > v->max)
            snprintf(problems + used, sizeof problems - used, "%s%s = %g %s must be <= %g", used ? "; " : "",
                     v->name, x, v->type == 'i' ? "(a whole number)" : v->unit, v->max);
    }
    if (!problems[0]) return WEC_OK;
    wec_log(m, WEC_ERROR, "%s: parameter out of its physical range: %s", m->name, problems);
    return WEC_ERROR;
}

int wec_exit_initialization(Instance *m) {
    if (m->s.terminated) return WEC_ERROR;
    if (m->s.initialized) return WEC_OK;
    if (check_parameters(m) != WEC_OK || model_initialize(m) != WEC_OK) return WEC_ERROR;
    m->s.initialized = 1;
    m->s.pending = 0;
    return WEC_OK;
}

/* ---- variables ---- */

/* whether the host may set this variable now (BlockMixin._host_sets); logs why not */
static int may_set(Instance *m, const VariableInfo *v, unsigned int vr) {
    if (!v) {
        wec_log(m, WEC_ERROR, "%s: no variable of that type has the value reference %u", m->name, vr);
        return 0;
    }
    if (m->s.terminated) {
        wec_log(m, WEC_ERROR, "%s: %s set after terminate; instantiate the FMU again", m->name, v->name);
        return 0;
    }
    if (v->causality == 'n') {
        wec_log(m, WEC_ERROR, "%s: %s is the independent variable and cannot be set", m->name, v->name);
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

int wec_get(Instance *m, char type, const unsigned int *vr, size_t n, void *values) {
    size_t k;
    if (m->s.pending) follow_inputs(m);
    for (k = 0; k < n; k++) {
        const VariableInfo *v = variable(vr[k], type);
        if (!v) {
            wec_log(m, WEC_ERROR, "%s: no variable of that type has the value reference %u", m->name, vr[k]);
            return WEC_ERROR;
        }
        if (type == 'r')
            ((double *)values)[k] = v->causality == 'n' ? m->s.time : m->s.r[v->index];
        else if (type == 'i')
            ((int *)values)[k] = m->s.i[v->index];
        else if (type == 'b')
            ((int *)values)[k] = m->s.b[v->index];
        else
            ((const char **)values)[k] = m->s.s[v->index];
    }
    return WEC_OK;
}

int wec_set(Instance *m, char type, const unsigned int *vr, size_t n, const void *values) {
    size_t k;
    for (k = 0; k < n; k++) {
        const VariableInfo *v = variable(vr[k], type);
        if (!may_set(m, v, vr[k])) return WEC_ERROR;
        if (type == 's') {
            const char *text = ((const char *const *)values)[k];
            if (!text || strlen(text) >= WEC_STRING_MAX) {
                wec_log(m, WEC_ERROR, "%s: %s: %s", m->name, v->name,
                        text ? "longer than the C FMU takes (1023 bytes)" : "a NULL string");
                return WEC_ERROR;
            }
        }
    }
    for (k = 0; k < n; k++) {
        const VariableInfo *v = variable(vr[k], type);
        if (type == 'r') {
            m->s.r[v->index] = ((const double *)values)[k];
            if (!m->s.initialized) m->s.set_before_init[v->index] = 1;
        } else if (type == 'i') {
            m->s.i[v->index] = ((const int *)values)[k];
        } else if (type == 'b') {
            m->s.b[v->index] = ((const int *)values)[k] != 0;
        } else {
            strcpy(m->s.s[v->index], ((const char *const *)values)[k]);
        }
    }
    if (m->s.initialized) m->s.pending = 1;
    return WEC_OK;
}

/* ---- stepping ---- */

int wec_do_step(Instance *m, double t, double h) {
    size_t k;
    if (m->s.terminated || !m->s.initialized) {
        wec_log(m, WEC_ERROR, "%s: doStep %s", m->name,
                m->s.terminated ? "after terminate" : "before the end of initialization");
        return WEC_ERROR;
    }
    if (!(h >= 0.0 && isfinite(h) && isfinite(t))) {
        wec_log(m, WEC_ERROR, "%s: doStep from t = %g s with step %g s: the step must be finite and >= 0", m->name, t, h);
        return WEC_ERROR;
    }
    if (!step_starts_where_last_ended(t, m->s.time)) {
        wec_log(m, WEC_ERROR, STEP_TIME_REFUSED, m->name, t, m->s.time);
        return WEC_ERROR;
    }
    for (k = 0; k < N_VARIABLES; k++) {
        const VariableInfo *v = &VARIABLES[k];
        if (v->causality == 'i' && v->type == 'r' && !isfinite(m->s.r[v->index])) {
            wec_log(m, WEC_ERROR, "%s: non-finite input at t = %g s: %s = %g", m->name, t, v->name, m->s.r[v->index]);
            return WEC_ERROR;
        }
    }
#ifdef MODEL_CHECKS_STEP
    if (model_check_step(m, t, h) != WEC_OK) return WEC_ERROR;
#endif
    if (m->s.pending && !STEP_PUBLISHES_OUTPUTS) follow_inputs(m);
    if (model_step(m, t, h) != WEC_OK) return WEC_ERROR;
    m->s.pending = 0;
    m->s.time = t + h;
    return WEC_OK;
}

/* ---- FMU states: copies of the State, serialized with a header ---- */

static StateCopy *live_state(Instance *m, void *state) {
    StateCopy *k;
    for (k = (StateCopy *)m->states; k; k = k->next)
        if ((void *)k == state) return k;
    return NULL;
}

int wec_get_state(Instance *m, void **state) {
    StateCopy *k = *state ? live_state(m, *state) : NULL;
    if (m->s.pending) follow_inputs(m);
    if (!k) {
        if (*state) {
            wec_log(m, WEC_ERROR, "%s: getFMUState into a state this instance did not hand out", m->name);
            return WEC_ERROR;
        }
        k = (StateCopy *)calloc(1, sizeof(StateCopy));
        if (!k) return WEC_ERROR;
        k->next = (StateCopy *)m->states;
        m->states = k;
    }
    k->s = m->s;
    *state = k;
    return WEC_OK;
}

int wec_set_state(Instance *m, void *state) {
    StateCopy *k = live_state(m, state);
    if (!k) {
        wec_log(m, WEC_ERROR, "%s: FMU state refused: not a live state of this instance (freed, or another's)",
                m->name);
        return WEC_ERROR;
    }
    m->s = k->s;
    return WEC_OK;
}

int wec_free_state(Instance *m, void **state) {
    StateCopy **link;
    if (!state || !*state) return WEC_OK;
    for (link = (StateCopy **)&m->states; *link; link = &(*link)->next) {
        if ((void *)*link == *state) {
            StateCopy *k = *link;
            *link = k->next;
            free(k);
            *state = NULL;
            return WEC_OK;
        }
    }
    wec_log(m, WEC_ERROR, "%s: freeFMUState of a state that is not live (freed already, or not this instance's)",
            m->name);
    return WEC_ERROR;
}

int wec_state_size(Instance *m, void *state, size_t *size) {
    if (!live_state(m, state)) return WEC_ERROR;
    *size = sizeof(StateHeader) + sizeof(State);
    return WEC_OK;
}

int wec_serialize(Instance *m, void *state, unsigned char *bytes, size_t size) {
    StateCopy *k = live_state(m, state);
    StateHeader header;
    if (!k || size < sizeof header + sizeof(State)) return WEC_ERROR;
    memset(&header, 0, sizeof header);
    strncpy(header.magic, STATE_MAGIC, sizeof header.magic - 1);
    strncpy(header.guid, MODEL_GUID, sizeof header.guid - 1);
    header.size = sizeof(State);
    header.checksum = fnv1a(&k->s, sizeof(State));
    memcpy(bytes, &header, sizeof header);
    memcpy(bytes + sizeof header, &k->s, sizeof(State));
    return WEC_OK;
}

int wec_deserialize(Instance *m, const unsigned char *bytes, size_t size, void **state) {
    StateHeader header;
    StateCopy *k;
    if (size != sizeof header + sizeof(State)) {
        wec_log(m, WEC_ERROR, "%s: FMU state refused: %lu bytes, a state of %s has %lu", m->name, (unsigned long)size,
                MODEL_NAME, (unsigned long)(sizeof header + sizeof(State)));
        return WEC_ERROR;
    }
    memcpy(&header, bytes, sizeof header);
    if (strncmp(header.magic, STATE_MAGIC, sizeof header.magic) != 0 || header.size != sizeof(State) ||
        strncmp(header.guid, MODEL_GUID, sizeof header.guid - 1) != 0) {
        wec_log(m, WEC_ERROR, "%s: FMU state refused: not a %s state of %s", m->name, STATE_MAGIC, MODEL_NAME);
        return WEC_ERROR;
    }
    if (header.checksum != fnv1a(bytes + sizeof header, sizeof(State))) {
        wec_log(m, WEC_ERROR, "%s: FMU state refused: altered (its checksum differs)", m->name);
        return WEC_ERROR;
    }
    k = (StateCopy *)calloc(1, sizeof(StateCopy));
    if (!k) return WEC_ERROR;
    memcpy(&k->s, bytes + sizeof header, sizeof(State));
    k->next = (StateCopy *)m->states;
    m->states = k;
    *state = k;
    return WEC_OK;
}
