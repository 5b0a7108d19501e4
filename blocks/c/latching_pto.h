/* LatchingPTO: the linear PTO that holds its joint when the rate crosses zero. */
#define PTO_LATCHING 1
#include "linear_pto.h"
