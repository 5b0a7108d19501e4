/* The guard's semantics, shared by its FMI 2.0 and 3.0 layers (see state_guard.h). */
#define _GNU_SOURCE
#include "state_guard.h"

#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "checksum.h"
#include "step_time.h"

/* the serialized state: this header, then the inner FMU's bytes */
typedef struct {
    char magic[8];
    uint64_t token, size, checksum;
    double time;
} GuardHeader;

static const char MAGIC[8] = "WECGRD1";
static char load_error[1024];
static void *handle;          /* pythonfmu's binary */
static char own_path[4096];   /* this guard's file */

int guard_load(void **table, const char *const *names, size_t n, void *own_symbol) {
    Dl_info self;
    char path[4096];
    if (!handle) {
        size_t len;
        if (!dladdr(own_symbol, &self) || !self.dli_fname || (len = strlen(self.dli_fname)) < 3 ||
            len + 16 > sizeof path) {
            snprintf(load_error, sizeof load_error, "the guard cannot find its own file");
            return -1;
        }
        memcpy(own_path, self.dli_fname, len + 1);
        memcpy(path, self.dli_fname, len - 3);   /* without ".so" */
        strcpy(path + len - 3, "_pythonfmu.so");
        handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            snprintf(load_error, sizeof load_error, "%s", dlerror());
            return -1;
        }
    }
    for (size_t k = 0; k < n; k++) table[k] = dlsym(handle, names[k]);
    return 0;
}

const char *guard_load_error(void) { return load_error; }

/* pythonfmu's binaries keep their interpreter guard (a std::shared_ptr) in a function-local static, which C++
   destroys among the process's exit handlers, and then reset it once more from their ELF destructor
   (finalizePythonInterpreter): a release of freed memory that corrupts the heap at exit now and then, in any
   host that does not reset it first (our master does; fmpy alone, fmusim do not). Registered after the
   binary's first instantiation, that is after that static's own destructor, this handler runs before it and
   resets the pointer first, leaving nothing to release twice; the guard pins itself (RTLD_NODELETE) so that the
   handler is still mapped at exit and never runs at a dlclose, while the host may still run other FMUs. */
static void reset_at_exit(void) {
    void (*finalize)(void) = (void (*)(void))dlsym(handle, "finalizePythonInterpreter");
    if (finalize) finalize();
}

static void reset_at_exit_once(void) {
    static int registered;
    if (registered || !handle) return;
    registered = 1;
    if (dlopen(own_path, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE)) atexit(reset_at_exit);
}

Guarded *guard_new(void *component, const char *name, const char *token, GuardReport *report, void *host_logger,
                   void *host_environment) {
    Guarded *g = (Guarded *)calloc(1, sizeof(Guarded));
    reset_at_exit_once();   /* (the inner instantiation has made pythonfmu's static) */
    if (!g) return NULL;
    g->component = component;
    g->name = strdup(name ? name : "");
    g->token = token ? fnv1a(token, strlen(token)) : 0;
    g->next_time = NAN;
    g->report = report;
    g->host_logger = host_logger;
    g->host_environment = host_environment;
    return g;
}

void guard_free(Guarded *g) {
    while (g->states) {
        GuardState *k = g->states;
        g->states = k->next;
        free(k);
    }
    free(g->name);
    free(g);
}

void guard_error(const Guarded *g, const char *format, ...) {
    char message[1024];
    va_list args;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    if (g->report) g->report(g, message);
}

int guard_check_time(const Guarded *g, double t) {
    if (step_starts_where_last_ended(t, g->next_time)) return GUARD_OK;
    guard_error(g, STEP_TIME_REFUSED, g->name, t, g->next_time);
    return GUARD_ERROR;
}

void guard_stepped(Guarded *g, double next_time) { g->next_time = next_time; }

static GuardState *live_state(const Guarded *g, const void *state) {
    for (GuardState *k = g->states; k; k = k->next)
        if ((const void *)k == state) return k;
    return NULL;
}

static GuardState *new_state(Guarded *g, void *inner, double time) {
    GuardState *k = (GuardState *)calloc(1, sizeof(GuardState));
    if (!k) return NULL;
    k->inner = inner;
    k->time = time;
    k->next = g->states;
    g->states = k;
    return k;
}

static GuardState *state_of(const Guarded *g, const void *state, const char *what) {
    GuardState *k = live_state(g, state);
    if (!k) guard_error(g, "%s: %s of a state that is not live (freed already, or not this instance's)", g->name, what);
    return k;
}

int guard_get_state(Guarded *g, const StateFunctions *f, void **state) {
    GuardState *k = NULL;
    void *inner = NULL;
    int status;
    if (*state && !(k = state_of(g, *state, "getFMUState into"))) return GUARD_ERROR;
    if ((status = f->get(g->component, &inner)) > GUARD_WARNING) return status;
    if (k) {
        f->free_state(g->component, &k->inner);
        k->inner = inner;
        k->time = g->next_time;
    } else if (!(k = new_state(g, inner, g->next_time))) {
        f->free_state(g->component, &inner);
        guard_error(g, "%s: getFMUState: out of memory", g->name);
        return GUARD_ERROR;
    }
    *state = k;
    return status;
}

int guard_set_state(Guarded *g, const StateFunctions *f, void *state) {
    GuardState *k = state_of(g, state, "setFMUState");
    int status;
    if (!k) return GUARD_ERROR;
    if ((status = f->set(g->component, k->inner)) <= GUARD_WARNING) g->next_time = k->time;
    return status;
}

int guard_free_state(Guarded *g, const StateFunctions *f, void **state) {
    GuardState **link;
    if (!state || !*state) return GUARD_OK;
    for (link = &g->states; *link; link = &(*link)->next) {
        if ((void *)*link == *state) {
            GuardState *k = *link;
            int status = f->free_state(g->component, &k->inner);
            *link = k->next;
            free(k);
            *state = NULL;
            return status;
        }
    }
    state_of(g, *state, "freeFMUState");
    return GUARD_ERROR;
}

int guard_state_size(Guarded *g, const StateFunctions *f, void *state, size_t *size) {
    GuardState *k = state_of(g, state, "serializedFMUStateSize");
    int status;
    if (!k) return GUARD_ERROR;
    status = f->size(g->component, k->inner, size);
    if (status <= GUARD_WARNING) *size += sizeof(GuardHeader);
    return status;
}

int guard_serialize_state(Guarded *g, const StateFunctions *f, void *state, char *bytes, size_t size) {
    GuardState *k = state_of(g, state, "serializeFMUState");
    GuardHeader header;
    int status;
    if (!k) return GUARD_ERROR;
    if (size < sizeof header) {
        guard_error(g, "%s: serializeFMUState into %zu bytes: its size is serializedFMUStateSize's", g->name, size);
        return GUARD_ERROR;
    }
    if ((status = f->serialize(g->component, k->inner, bytes + sizeof header, size - sizeof header)) > GUARD_WARNING)
        return status;
    memcpy(header.magic, MAGIC, sizeof header.magic);
    header.token = g->token;
    header.size = size - sizeof header;
    header.checksum = fnv1a(bytes + sizeof header, size - sizeof header);
    header.time = k->time;
    memcpy(bytes, &header, sizeof header);
    return status;
}

int guard_deserialize_state(Guarded *g, const StateFunctions *f, const char *bytes, size_t size, void **state) {
    GuardHeader header;
    void *inner = NULL;
    GuardState *k;
    int status;
    const char *problem = NULL;
    if (!bytes || size < sizeof header) {
        problem = "too short to be one";
    } else {
        memcpy(&header, bytes, sizeof header);
        if (memcmp(header.magic, MAGIC, sizeof MAGIC) != 0) problem = "not a serialized state of a wec-fmu Python FMU";
        else if (header.token != g->token) problem = "the state of another FMU (its GUID differs)";
        else if (header.size != size - sizeof header) problem = "of another length than it was written with";
        else if (header.checksum != fnv1a(bytes + sizeof header, size - sizeof header)) problem = "altered (its checksum differs)";
    }
    if (problem) {
        guard_error(g, "%s: deserializeFMUState: %zu bytes refused: %s", g->name, size, problem);
        return GUARD_ERROR;
    }
    if ((status = f->deserialize(g->component, bytes + sizeof header, size - sizeof header, &inner)) > GUARD_WARNING)
        return status;
    if (!(k = new_state(g, inner, header.time))) {
        f->free_state(g->component, &inner);
        guard_error(g, "%s: deserializeFMUState: out of memory", g->name);
        return GUARD_ERROR;
    }
    *state = k;
    return status;
}
