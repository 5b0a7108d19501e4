/* The co-simulation kernel's fixed-step loop in C (orchestrator/cosim/compiled.py builds and drives it).

   The same pass as kernel.Kernel._pass for an explicit coupling without event splitting: every FMU stepped once
   from t to t + h in Gauss-Seidel or Jacobi order, each input a constant a cur + b prev + c over the step (the
   weights of kernel.input_weights, computed in Python and handed over), the feedthrough outputs brought to their
   end-of-step inputs (kernel.Kernel._update_feedthrough), the runner's check that no value read is NaN or beyond
   max_magnitude, and a row of the recorded signals every `every` steps into a buffer that Python writes out.
   The FMUs are called through their own function pointers (FMI 2.0 or 3.0), the status checked here; a failed
   call, a value not finite, an FMU that asks to stop or a full buffer returns to Python, which says why.
   Floating-point expressions are written in the order of the Python kernel's (and built without contraction),
   so that both loops give the same bits. */

#include <math.h>
#include <stddef.h>
#include <stdio.h>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

/* what wec_run returns */
enum { RUN_DONE = 0, RUN_CALL_FAILED = 1, RUN_NOT_FINITE = 2, RUN_TERMINATE = 3, RUN_ROWS_FULL = 4, RUN_EVENT = 5 };
/* which call failed (kernel.Instance.RAW_NAMES, then the FMU-state calls) */
enum { CALL_SET = 0, CALL_STEP = 1, CALL_GET = 2, CALL_GET_STATE = 3, CALL_SET_STATE = 4, CALL_FREE_STATE = 5 };

typedef struct {
    int fmi3;                       /* 0: FMI 2.0, 1: FMI 3.0 */
    void *set_real, *do_step, *get_real, *instance;
    int n_in;                       /* connected Real inputs */
    const unsigned *in_vrs;
    double *in_values;
    const int *term_slot;           /* per input: in = a cur[slot] + b prev[slot] + c */
    const double *term_a, *term_b, *term_c;
    const int *link_before;         /* per input: its source steps before this FMU (Gauss-Seidel) */
    const double *link_factor, *link_offset;
    int n_out;                      /* Real outputs read every step */
    const unsigned *out_vrs;
    double *out_values;
    const int *out_slots;
    int feedthrough;                /* kernel.Plan.feedthrough */
    int n_ft;                       /* outputs read every step that depend directly on connected inputs */
    const unsigned *ft_vrs;
    double *ft_values;
    const int *ft_slots;
    int ft_recorded;                /* a recorded output depends directly on a connected input */
    int n_rec;                      /* recorded Real signals of this FMU */
    const unsigned *rec_vrs;
    double *rec_values;
    const int *rec_columns;         /* their columns in a row (after the time) */
    int n_irec;                     /* recorded Integer signals of this FMU (FMI 2.0 Integer, FMI 3.0 Int32) */
    void *get_integer;
    const unsigned *irec_vrs;
    int *irec_values;
    const int *irec_columns;
    int event_index;                /* the place in out_values of its event-time output, or -1 */
    int rollback;                   /* a step with an event puts it back (kernel.Kernel.rollback) */
    void *get_state, *set_state, *free_state;
    int keep_state;                 /* its state is saved into the same FMUstate every step (ours: they allow it) */
    void *kept;                     /* that FMUstate, freed by wec_free_states */
} Component;

typedef struct {
    int n_components;
    Component *components;          /* in execution order */
    int gauss_seidel;
    int n_ft_order;                 /* the feedthrough plans in kernel.Kernel._feedthrough_order */
    const int *ft_order;
    int n_late;                     /* of those, the ones with an input from later in the order */
    const int *late;
    int n_slots;
    double *cur, *prev;
    double t0, h, max_magnitude;
    long n_steps, every;
    long step, next_record;         /* the next step to take; the step after which the next row falls due */
    int n_columns;                  /* the time and the recorded signals */
    const int *integer_columns;     /* per column: an Integer signal's (written as an integer) */
    int n_slot_columns;             /* recorded signals the step has read already: from cur, not read again */
    const int *slot_column_slots, *slot_column_columns;
    double *rows;
    long max_rows, n_rows;
    int sampling;                   /* keep every step's time and values (the summary's samples) */
    double *samples;                /* per step: t, then cur */
    long n_samples;                 /* (at most the steps of one call of wec_run) */
    int terminate;                  /* 1 + the place in the order of an FMU that asked to stop, or 0 */
    int events;                     /* FMUs report events and the step is rolled back at one (kernel.Kernel._advance) */
    double margin;                  /* an event this close to either end of the step is not split off */
    double *start_cur, *start_prev; /* cur and prev at the start of the step the states were saved at */
    double event_time;              /* the event that ended the last call (RUN_EVENT) */
    int save_every;                 /* save the states every this many steps (1: every step, as the Python kernel) */
    long saved_step, saved_next_record;  /* the step the saved states start (-1: none), next_record then */
    int fail_component, fail_call, fail_status;
} Loop;

static int set_real(const Component *c, const unsigned *vrs, size_t n, const double *values) {
    if (c->fmi3)
        return ((fmi3SetFloat64TYPE *)c->set_real)(c->instance, vrs, n, values, n);
    return ((fmi2SetRealTYPE *)c->set_real)(c->instance, vrs, n, values);
}

static int get_real(const Component *c, const unsigned *vrs, size_t n, double *values) {
    if (c->fmi3)
        return ((fmi3GetFloat64TYPE *)c->get_real)(c->instance, vrs, n, values, n);
    return ((fmi2GetRealTYPE *)c->get_real)(c->instance, vrs, n, values);
}

/* doStep; *terminate: an FMI 3.0 FMU asked to end the simulation */
static int do_step(const Component *c, double t, double h, int *terminate) {
    if (c->fmi3) {
        fmi3Boolean event = fmi3False, stop = fmi3False, early = fmi3False;
        fmi3Float64 last = t;
        int status = ((fmi3DoStepTYPE *)c->do_step)(c->instance, t, h, fmi3True, &event, &stop, &early, &last);
        *terminate = stop ? 1 : 0;
        return status;
    }
    *terminate = 0;
    return ((fmi2DoStepTYPE *)c->do_step)(c->instance, t, h, fmi2True);
}

static int failed(Loop *L, int k, int call, int status) {
    L->fail_component = k;
    L->fail_call = call;
    L->fail_status = status;
    return RUN_CALL_FAILED;
}

/* kernel.Kernel._update_feedthrough with ratio 1 */
static int update_feedthrough(Loop *L, int k, int recording, int exact) {
    Component *c = &L->components[k];
    double *cur = L->cur, *prev = L->prev;
    if (!(c->n_ft || (recording && c->ft_recorded)))
        return 0;
    for (int i = 0; i < c->n_in; i++) {
        int slot = c->term_slot[i];
        double x = cur[slot];
        if (!exact && !c->link_before[i])
            x = x + 1.0 * (x - prev[slot]);
        c->in_values[i] = c->link_factor[i] * x + c->link_offset[i];
    }
    int status = set_real(c, c->in_vrs, (size_t)c->n_in, c->in_values);
    if (status > 1)
        return failed(L, k, CALL_SET, status);
    if (c->n_ft) {
        status = get_real(c, c->ft_vrs, (size_t)c->n_ft, c->ft_values);
        if (status > 1)
            return failed(L, k, CALL_GET, status);
        for (int i = 0; i < c->n_ft; i++)
            cur[c->ft_slots[i]] = c->ft_values[i];
    }
    return 0;
}

/* kernel.Kernel._pass, explicit, ratio 1, no events, from the FMU at `first` in the order on */
static int one_pass(Loop *L, double t, double h, int recording, int first) {
    double *cur = L->cur, *prev = L->prev;
    int last = L->n_components - 1, stop;
    for (int k = first; k < L->n_components; k++) {
        Component *c = &L->components[k];
        int status;
        if (c->n_in) {
            for (int i = 0; i < c->n_in; i++) {
                int slot = c->term_slot[i];
                c->in_values[i] = c->term_a[i] * cur[slot] + c->term_b[i] * prev[slot] + c->term_c[i];
            }
            status = set_real(c, c->in_vrs, (size_t)c->n_in, c->in_values);
            if (status > 1)
                return failed(L, k, CALL_SET, status);
        }
        status = do_step(c, t, h, &stop);
        if (status > 1)
            return failed(L, k, CALL_STEP, status);
        if (stop)
            L->terminate = k + 1;
        if (!L->gauss_seidel) {
            if (L->events && c->event_index >= 0) {  /* Jacobi steps the FMUs with events first */
                status = get_real(c, c->out_vrs, (size_t)c->n_out, c->out_values);
                if (status > 1)
                    return failed(L, k, CALL_GET, status);
                double at = c->out_values[c->event_index];
                if (t + L->margin < at && at < t + h - L->margin) {
                    L->event_time = at;
                    return RUN_EVENT;
                }
            }
            continue;
        }
        if (c->n_out) {
            status = get_real(c, c->out_vrs, (size_t)c->n_out, c->out_values);
            if (status > 1)
                return failed(L, k, CALL_GET, status);
            for (int i = 0; i < c->n_out; i++) {
                prev[c->out_slots[i]] = cur[c->out_slots[i]];
                cur[c->out_slots[i]] = c->out_values[i];
            }
        }
        if (L->events && c->event_index >= 0) {
            double at = c->out_values[c->event_index];
            if (t + L->margin < at && at < t + h - L->margin) {
                L->event_time = at;
                return RUN_EVENT;
            }
        }
        if (c->feedthrough && (status = update_feedthrough(L, k, recording, 0)))
            return status;
        if (c->n_out && k < last) {
            double total = 0.0;
            for (int i = 0; i < c->n_out; i++)
                total += c->out_values[i];
            if (total - total != 0.0)  /* NaN or Inf: stop before it reaches another FMU */
                return 0;
        }
    }
    if (L->gauss_seidel) {
        for (int j = 0; j < L->n_late; j++) {
            int status = update_feedthrough(L, L->late[j], recording, 1);
            if (status)
                return status;
        }
        return 0;
    }
    for (int i = 0; i < L->n_slots; i++)
        prev[i] = cur[i];
    for (int k = 0; k < L->n_components; k++) {
        Component *c = &L->components[k];
        if (c->n_out) {
            int status = get_real(c, c->out_vrs, (size_t)c->n_out, c->out_values);
            if (status > 1)
                return failed(L, k, CALL_GET, status);
            for (int i = 0; i < c->n_out; i++)
                cur[c->out_slots[i]] = c->out_values[i];
        }
    }
    for (int j = 0; j < L->n_ft_order; j++) {
        int status = update_feedthrough(L, L->ft_order[j], recording, 1);
        if (status)
            return status;
    }
    return 0;
}

/* the recorded signals now, a row of the buffer: the time, then each signal in its column */
static int record(Loop *L, double t) {
    double *row = L->rows + L->n_rows * L->n_columns;
    row[0] = t;
    for (int i = 0; i < L->n_slot_columns; i++)
        row[1 + L->slot_column_columns[i]] = L->cur[L->slot_column_slots[i]];
    for (int k = 0; k < L->n_components; k++) {
        Component *c = &L->components[k];
        if (!c->n_rec)
            continue;
        int status = get_real(c, c->rec_vrs, (size_t)c->n_rec, c->rec_values);
        if (status > 1)
            return failed(L, k, CALL_GET, status);
        for (int i = 0; i < c->n_rec; i++)
            row[1 + c->rec_columns[i]] = c->rec_values[i];
    }
    for (int k = 0; k < L->n_components; k++) {
        Component *c = &L->components[k];
        if (!c->n_irec)
            continue;
        int status = c->fmi3 ? ((fmi3GetInt32TYPE *)c->get_integer)(c->instance, c->irec_vrs, (size_t)c->n_irec,
                                                                     c->irec_values, (size_t)c->n_irec)
                             : ((fmi2GetIntegerTYPE *)c->get_integer)(c->instance, c->irec_vrs, (size_t)c->n_irec,
                                                                      c->irec_values);
        if (status > 1)
            return failed(L, k, CALL_GET, status);
        for (int i = 0; i < c->n_irec; i++)
            row[1 + c->irec_columns[i]] = (double)c->irec_values[i];
    }
    L->n_rows++;
    return 0;
}

/* the FMU states of the FMUs a step with an event puts back: get (into states), set or free them all */
static int states(Loop *L, void **saved, int call) {
    for (int k = 0; k < L->n_components; k++) {
        Component *c = &L->components[k];
        int status;
        if (!c->rollback && L->save_every <= 1)  /* (saved every few steps: all, since all are stepped again) */
            continue;
        if (call == CALL_GET_STATE) {  /* FMI: a state given back to fmi2GetFMUstate is overwritten */
            saved[k] = c->keep_state ? c->kept : NULL;
            status = ((fmi2GetFMUstateTYPE *)c->get_state)(c->instance, &saved[k]);
            if (c->keep_state)
                c->kept = saved[k];
        } else if (call == CALL_SET_STATE) {
            status = ((fmi2SetFMUstateTYPE *)c->set_state)(c->instance, c->keep_state ? c->kept : saved[k]);
        } else if (!c->keep_state) {
            status = ((fmi2FreeFMUstateTYPE *)c->free_state)(c->instance, &saved[k]);
        } else {
            status = 0;
        }
        if (status > 1)
            return failed(L, k, call, status);
    }
    return 0;
}

/* a pass with the rollback of kernel.Kernel._advance: the FMUs' states saved at the start of the step; at an event
   the FMUs and cur, prev are put back to the start of the step and RUN_EVENT returned (the Python kernel then
   splits the step). With save_every > 1 (every FMU is ours: they overwrite a kept state and step the same from a
   restored one) every FMU's state is saved every save_every steps only, and put back to the start of the step
   with the event by taking again, from the states saved, the steps since: the same calls with the same values,
   so the same bits, with a state copy every save_every steps instead of every step. */
static int pass_with_events(Loop *L, long step, double t, int recording, void **saved) {
    int status;
    int every_step = L->save_every <= 1;
    if (every_step || L->saved_step < 0 || step - L->saved_step >= L->save_every) {
        if ((status = states(L, saved, CALL_GET_STATE)))
            return status;
        L->saved_step = step;
        L->saved_next_record = L->next_record;
        for (int i = 0; i < L->n_slots; i++) {
            L->start_cur[i] = L->cur[i];
            L->start_prev[i] = L->prev[i];
        }
    }
    status = one_pass(L, t, L->h, recording, 0);
    if (status == RUN_EVENT) {
        double at = L->event_time;
        int put = states(L, saved, CALL_SET_STATE), terminate = L->terminate;
        for (int i = 0; i < L->n_slots; i++) {
            L->cur[i] = L->start_cur[i];
            L->prev[i] = L->start_prev[i];
        }
        long next_record = L->saved_next_record;
        L->events = 0;  /* (the steps taken again had no event) */
        for (long again = L->saved_step; again < step && !put; again++) {
            int row = again + 1 == next_record || again + 1 == L->n_steps;
            if (row)
                next_record += L->every;
            put = one_pass(L, L->t0 + again * L->h, L->h, row, 0);
        }
        L->events = 1;
        L->terminate = terminate;
        L->saved_step = -1;
        L->event_time = at;
        status = put ? put : RUN_EVENT;
    }
    if (every_step) {
        int freed = states(L, saved, CALL_FREE_STATE);
        if (!status)
            status = freed;
    }
    return status;
}

/* The step L->step, its pass from the FMU at `first` in the order on (0, or the one after an FMU that discarded
   the step yet reached its end); RUN_DONE, or why the run stops (after the step, its row recorded when due). */
static int take_step(Loop *L, int first) {
    long step = L->step;
    int recording = step + 1 == L->next_record || step + 1 == L->n_steps;
    double t = L->t0 + step * L->h;
    void *saved[L->n_components > 0 ? L->n_components : 1];
    int status = L->events && first == 0 ? pass_with_events(L, step, t, recording, saved)
                                         : one_pass(L, t, L->h, recording, first);
    if (status)
        return status;
    L->step = step + 1;
    double t_next = L->t0 + (step + 1) * L->h, total = 0.0;
    for (int i = 0; i < L->n_slots; i++)
        total += L->cur[i];
    if (total - total != 0.0 || fabs(total) > L->max_magnitude)
        return RUN_NOT_FINITE;
    if (L->sampling) {
        double *sample = L->samples + L->n_samples * (1 + L->n_slots);
        sample[0] = t_next;
        for (int i = 0; i < L->n_slots; i++)
            sample[1 + i] = L->cur[i];
        L->n_samples++;
    }
    if (recording) {
        L->next_record += L->every;
        if ((status = record(L, t_next)))
            return status;
    }
    return L->terminate ? RUN_TERMINATE : RUN_DONE;
}

/* Steps from L->step up to (not including) until_step (at most the samples' room); RUN_DONE, or why it stopped. */
int wec_run(Loop *L, long until_step) {
    while (L->step < until_step) {
        int recording = L->step + 1 == L->next_record || L->step + 1 == L->n_steps;
        if (recording && L->n_rows >= L->max_rows)
            return RUN_ROWS_FULL;
        int status = take_step(L, 0);
        if (status)
            return status;
    }
    return RUN_DONE;
}

/* The rest of step L->step after the FMU at first - 1 in the order discarded it yet reached its end. */
int wec_finish_step(Loop *L, int first) {
    return take_step(L, first);
}

/* Python's repr of a double (PyOS_double_to_string(x, 'r', 0, Py_DTSF_ADD_DOT_0, NULL), as float_repr calls it),
   handed over by the caller with PyMem_Free: the CSV's numbers are the Python kernel's text, byte for byte. */
typedef char *(*double_to_string_t)(double value, char format, int precision, int flags, int *type);
typedef void (*mem_free_t)(void *memory);
#define PY_DTSF_ADD_DOT_0 0x02

#ifdef WEC_SHORTEST
int wec_repr(double value, char *out); /* shortest.cc: Python's repr by double-conversion */
int wec_fast_repr(void) { return 1; }
#else
int wec_fast_repr(void) { return 0; }
#endif

/* The first n_rows rows of the buffer as CSV text (CsvRecorder.write's: the values by repr, comma-separated, a
   newline after each row) into out; the bytes written, or -1 when out is too small. Called with the GIL held. */
long wec_format_rows(Loop *L, long n_rows, void *to_string, void *mem_free, char *out, long capacity) {
    long used = 0;
    for (long r = 0; r < n_rows; r++) {
        const double *row = L->rows + r * L->n_columns;
        for (int j = 0; j < L->n_columns; j++) {
            if (L->integer_columns[j]) {  /* an Integer: repr of an int */
                char digits[16];
                int n = snprintf(digits, sizeof digits, "%d", (int)row[j]);
                if (used + n + 1 > capacity)
                    return -1;
                for (int i = 0; i < n; i++)
                    out[used++] = digits[i];
                out[used++] = j + 1 < L->n_columns ? ',' : '\n';
                continue;
            }
#ifdef WEC_SHORTEST
            if (used + 32 > capacity)
                return -1;
            used += wec_repr(row[j], out + used);
            out[used++] = j + 1 < L->n_columns ? ',' : '\n';
            (void)to_string, (void)mem_free;
#else
            char *text = ((double_to_string_t)to_string)(row[j], 'r', 0, PY_DTSF_ADD_DOT_0, NULL);
            if (text == NULL)
                return -1;
            long n = 0;
            while (text[n])
                n++;
            if (used + n + 1 > capacity) {
                ((mem_free_t)mem_free)(text);
                return -1;
            }
            for (long i = 0; i < n; i++)
                out[used++] = text[i];
            out[used++] = j + 1 < L->n_columns ? ',' : '\n';
            ((mem_free_t)mem_free)(text);
#endif
        }
    }
    return used;
}

/* The FMUstates kept from step to step, freed (at the end of the loop's run). */
int wec_free_states(Loop *L) {
    int worst = 0;
    for (int k = 0; k < L->n_components; k++) {
        Component *c = &L->components[k];
        if (c->kept) {
            int status = ((fmi2FreeFMUstateTYPE *)c->free_state)(c->instance, &c->kept);
            c->kept = NULL;
            if (status > worst)
                worst = status;
        }
    }
    return worst;
}
