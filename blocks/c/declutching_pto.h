/* DeclutchingPTO: the linear PTO switched off for a fraction of each half-cycle. */
#define PTO_DECLUTCHING 1
#include "linear_pto.h"
