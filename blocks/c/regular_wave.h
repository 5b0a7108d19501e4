/* The regular wave of a floating body or a device (blocks/regular_wave.py): one component. */
#define WAVE_COMPONENTS 1
#include "wave_train.h"
typedef struct {
    WaveTrain train;
} ModelData;
#define STEP_PUBLISHES_OUTPUTS 1
