/* A guard over the binary of pythonfmu's FMUs (pythonfmu's C++ layer, loaded beside it as <model>_pythonfmu.so).

   pythonfmu hands the host the Python object of an FMU state as its pointer and frees it with Py_XDECREF, so a
   state freed twice, or a pointer that was never a state, crashes the host; it accepts any bytes as a serialized
   state, and a doStep from any time. The guard keeps a table of the states it handed out (a state is the guard's
   own record, the inner state stays hidden), writes a header with a checksum and the instance's token before the
   serialized bytes, and checks that every doStep starts where the last one ended: what does not hold is refused
   with an error status and a log line, and the instance stays usable. The version files (guard_fmi2.c,
   guard_fmi3.c) translate between FMI and these functions; every other function is forwarded as it is. */
#ifndef STATE_GUARD_H
#define STATE_GUARD_H

#include <stddef.h>
#include <stdint.h>

enum { GUARD_OK = 0, GUARD_WARNING = 1, GUARD_ERROR = 3 };

typedef struct GuardState {
    struct GuardState *next;
    void *inner;            /* the inner FMU's state */
    double time;            /* where the next doStep starts once this state is set (NaN: not known) */
} GuardState;

struct Guarded;
/* log an error of the instance through its host's logger */
typedef void GuardReport(const struct Guarded *g, const char *message);

typedef struct Guarded {
    void *component;        /* the inner FMU's instance */
    char *name;
    uint64_t token;         /* FNV-1a of the GUID (FMI 2.0) or instantiation token (FMI 3.0) */
    double next_time;       /* where the next doStep must start (NaN: not known) */
    GuardState *states;
    GuardReport *report;
    void *host_logger, *host_environment;
} Guarded;

/* The inner FMU's state functions, status as int (the FMI statuses of both versions: 0 OK ... 4 fatal). */
typedef struct {
    int (*get)(void *component, void **state);
    int (*set)(void *component, void *state);
    int (*free_state)(void *component, void **state);
    int (*size)(void *component, void *state, size_t *size);
    int (*serialize)(void *component, void *state, char *bytes, size_t size);
    int (*deserialize)(void *component, const char *bytes, size_t size, void **state);
} StateFunctions;

/* the inner library's functions by name, from <this library>_pythonfmu.so; 0 when it loaded */
int guard_load(void **table, const char *const *names, size_t n, void *own_symbol);
const char *guard_load_error(void);

Guarded *guard_new(void *component, const char *name, const char *token, GuardReport *report, void *host_logger,
                   void *host_environment);
void guard_free(Guarded *g);
void guard_error(const Guarded *g, const char *format, ...);

/* doStep: GUARD_OK when it starts where the last step ended (or the time is not known); guard_stepped after it */
int guard_check_time(const Guarded *g, double t);
void guard_stepped(Guarded *g, double next_time);

int guard_get_state(Guarded *g, const StateFunctions *f, void **state);
int guard_set_state(Guarded *g, const StateFunctions *f, void *state);
int guard_free_state(Guarded *g, const StateFunctions *f, void **state);
int guard_state_size(Guarded *g, const StateFunctions *f, void *state, size_t *size);
int guard_serialize_state(Guarded *g, const StateFunctions *f, void *state, char *bytes, size_t size);
int guard_deserialize_state(Guarded *g, const StateFunctions *f, const char *bytes, size_t size, void **state);

#endif
