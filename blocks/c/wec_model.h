/* What a block's model file gives the generic FMI layer (wec_fmi2.c), and what it may use of it.
 *
 * A C FMU's sources are: the standard FMI headers, this file, wec_fmi2.c (the one FMI layer of every block),
 * wecphys.c/.h (the physics, a C mirror of blocks/wecphys), the block's model file and variables.h, which
 * `orchestrator build --target c` writes from the block's model description: the variables' indices
 * (R_<name> into the Real array, I_<name> into the Integer array, B_<name> into the Boolean array), their
 * start values, causalities and ranges, and the model's constants.
 *
 * A model file defines ModelData (plain numbers, no pointers: an FMU state is a copy of it) in its header
 * model.h and the four functions below; it reads and writes variables as R(name), I(name), B(name) and its own
 * data as D. */
#ifndef WEC_MODEL_H
#define WEC_MODEL_H

#include <stddef.h>

#include "fmi2Functions.h"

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

struct Instance {
    State s;
    char *name;
    fmi2CallbackFunctions callbacks;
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
void model_inputs_changed(Instance *m);   /* the outputs with direct feedthrough from the current inputs */
int model_check_step(Instance *m, double t, double h);   /* before the step: may refuse it */
int model_step(Instance *m, double t, double h);

/* what the layer gives the model */
void wec_log(Instance *m, int status, const char *format, ...);
const char *wec_instance_name(Instance *m);
int wec_was_set(Instance *m, int real_index);   /* whether the host set this Real before initialization */
const char *wec_real_name(int real_index);      /* the name of a Real variable */

#endif
