/* What a block's model file gives the generic FMI layer, and what it may use of it.
 *
 * A C FMU's sources are: the standard FMI headers, this file, wec_core.c (instances, variables, the call sequence
 * and FMU states of every block, whatever the FMI version) under wec_fmi2.c or wec_fmi3.c (the FMI 2.0 or 3.0
 * functions over it), wecphys.c/.h (the physics, a C mirror of blocks/wecphys), the block's model file and
 * variables.h, which
 * `orchestrator build --target c` writes from the block's model description: the variables' indices
 * (R_<name> into the Real array, I_<name> into the Integer array, B_<name> into the Boolean array), their
 * start values, causalities and ranges, and the model's constants.
 *
 * A model file defines ModelData (plain numbers, no pointers: an FMU state is a copy of it) in its header
 * (MODEL_HEADER), model_initialize and model_step, and, when its header says so (MODEL_HAS_FEEDTHROUGH,
 * MODEL_CHECKS_STEP), model_inputs_changed and model_check_step; it reads and writes variables as R(name), I(name), B(name) and its own
 * data as D. */
#ifndef WEC_MODEL_H
#define WEC_MODEL_H

#include <stddef.h>

#define WEC_OK 0
#define WEC_WARNING 1
#define WEC_ERROR 3

typedef struct Instance Instance;

/* one FMI variable: what the layer checks before the host sets it */
typedef struct {
    const char *name;
    char type;          /* 'r' Real, 'i' Integer, 'b' Boolean, 's' String */
    int index;          /* into the array of its type */
    char causality;     /* 'p' parameter, 'i' input, 'o' output, 'l' local, 'n' independent */
    const char *unit;   /* "" when none */
    int has_min, has_max, exclusive_min;
    double min, max;
} VariableInfo;

#define WEC_STRING_MAX 1024   /* the longest String value (a file path) with its terminating NUL */

#include "variables.h"   /* this FMU's variables and constants; it names the model's header */
#include MODEL_HEADER    /* the model's ModelData and STEP_PUBLISHES_OUTPUTS */

/* everything an FMU state holds: the variables, the model's data and the layer's flags */
typedef struct {
    double r[N_REAL > 0 ? N_REAL : 1];
    int i[N_INTEGER > 0 ? N_INTEGER : 1];
    int b[N_BOOLEAN > 0 ? N_BOOLEAN : 1];
    char s[N_STRING > 0 ? N_STRING : 1][WEC_STRING_MAX];
    char set_before_init[N_REAL > 0 ? N_REAL : 1];
    ModelData data;
    double time, start_time;
    int initialized, terminated, pending;
} State;

#ifndef MODEL_HAS_CACHE
typedef struct {
    int unused;
} ModelCache;   /* what a model keeps outside its FMU state (a pure function of its parameters) */
#endif

struct StateCopy;

/* how the FMI layer passes a log line to its host */
typedef void (*WecLogger)(Instance *m, int status, const char *category, const char *message);

struct Instance {
    State s;
    char *name;
    WecLogger logger;                 /* NULL: the host takes no log */
    void *host_logger, *environment;  /* the host's callback and its environment, for the FMI layer */
    int logging;
    struct StateCopy *states;   /* the FMU states handed out and not yet freed */
    ModelCache cache;
};

#define R(name) (m->s.r[R_##name])
#define I(name) (m->s.i[I_##name])
#define B(name) (m->s.b[B_##name])
#define S(name) (m->s.s[S_##name])
#define D (m->s.data)

/* the model's part: every function returns WEC_OK or WEC_ERROR (after wec_log explained why) */
int model_initialize(Instance *m);
void model_inputs_changed(Instance *m);   /* MODEL_HAS_FEEDTHROUGH: the outputs with direct feedthrough */
int model_check_step(Instance *m, double t, double h);   /* MODEL_CHECKS_STEP: before the step, may refuse it */
int model_step(Instance *m, double t, double h);

/* the core the FMI layers share (wec_core.c); statuses WEC_OK, WEC_WARNING, WEC_ERROR */
Instance *wec_instantiate(const char *name, const char *guid, int logging, WecLogger logger, void *host_logger,
                          void *environment);
void wec_free(Instance *m);
void wec_reset(Instance *m);
int wec_setup(Instance *m, double start_time);
int wec_exit_initialization(Instance *m);
int wec_get(Instance *m, char type, const unsigned int *vr, size_t n, void *values);   /* double, int, char * */
int wec_set(Instance *m, char type, const unsigned int *vr, size_t n, const void *values);
int wec_do_step(Instance *m, double t, double h);
int wec_get_state(Instance *m, void **state);
int wec_set_state(Instance *m, void *state);
int wec_free_state(Instance *m, void **state);
int wec_state_size(Instance *m, void *state, size_t *size);
int wec_serialize(Instance *m, void *state, unsigned char *bytes, size_t size);
int wec_deserialize(Instance *m, const unsigned char *bytes, size_t size, void **state);

/* what the layer gives the model */
void wec_log(Instance *m, int status, const char *format, ...);
const char *wec_instance_name(Instance *m);
int wec_was_set(Instance *m, int real_index);   /* whether the host set this Real before initialization */
const char *wec_real_name(int real_index);      /* the name of a Real variable */

#endif
