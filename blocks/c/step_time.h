/* Where a co-simulation step may start: at the end of the one before (FMI), within rounding. Shared by the C FMUs
   (wec_core.c) and the guard of the Python FMUs (guard/state_guard.c). */
#ifndef STEP_TIME_H
#define STEP_TIME_H

#include <math.h>

/* a step may start this far from where the last one ended, relative to the time (at least 1 ns): the host's
   t0 + n h and the FMU's t + h differ by rounding only */
#define STEP_TIME_TOLERANCE 1e-9

/* the log line of a step refused (the instance's name, the step's start, the last step's end) */
#define STEP_TIME_REFUSED                                                                                           \
    "%s: doStep from t = %.17g s, where the last step ended at t = %.17g s: a co-simulation step starts at the "   \
    "end of the one before (FMI); set an FMU state to go back"

static inline int step_starts_where_last_ended(double t, double last_end) {
    return isnan(last_end) || fabs(t - last_end) <= STEP_TIME_TOLERANCE * fmax(1.0, fabs(last_end));
}

#endif
