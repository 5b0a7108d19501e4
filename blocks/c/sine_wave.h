/* SineWave: no data beyond its variables. */
typedef struct {
    int unused;
} ModelData;
#define STEP_PUBLISHES_OUTPUTS 1
