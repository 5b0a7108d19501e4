/* The irregular wave of a floating body or a device (blocks/irregular_wave.py): up to 5000 components. */
#define WAVE_COMPONENTS 5000
#include "seastate.h"
#include "wave_train.h"
typedef struct {
    WaveTrain train;
} ModelData;
#define STEP_PUBLISHES_OUTPUTS 1
