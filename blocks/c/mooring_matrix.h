/* MooringMatrix: its matrices (read at initialization), the force of the inputs set, the energies. */
#include "wecphys.h"
typedef struct {
    double K[36], C[36], F0[6], F[6], work, dissipated;
} ModelData;
#define MODEL_HAS_FEEDTHROUGH 1
#define STEP_PUBLISHES_OUTPUTS 0
