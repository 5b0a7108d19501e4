/* LinearPTO and RotaryPTO (the same law on a prismatic or a revolute joint): the energies. */
#include "wecphys.h"
typedef struct {
    double energy, energy_elec, energy_brake, t_now;
    int held;
    Latching latching;
    Declutching declutching;
} ModelData;
#define MODEL_HAS_FEEDTHROUGH 1
#define STEP_PUBLISHES_OUTPUTS 0
