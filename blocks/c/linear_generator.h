/* LinearGenerator: the coil circuit and whether the sign of B was warned of. */
#include "wecphys.h"
typedef struct {
    CoilCircuit circuit;
    int sign_warned;
} ModelData;
#define MODEL_HAS_FEEDTHROUGH 1
#define STEP_PUBLISHES_OUTPUTS 1
