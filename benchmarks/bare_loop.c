/* The bare C loop of benchmark (m): over the same FMUs and buffers as the compiled loop (orchestrator/cosim/loop.c,
   included for its structures and calls), each step sets the inputs as they stand, steps, gets the outputs:
   no input weights, feedthrough, checks, events or rows. What a master cannot do with less. */
#include "../orchestrator/cosim/loop.c"

int wec_bare(Loop *L, long n_steps) {
    for (long step = 0; step < n_steps; step++) {
        double t = L->t0 + step * L->h;
        for (int k = 0; k < L->n_components; k++) {
            Component *c = &L->components[k];
            int stop;
            if (c->n_in && set_real(c, c->in_vrs, (size_t)c->n_in, c->in_values) > 1)
                return 1;
            if (do_step(c, t, L->h, &stop) > 1)
                return 1;
            if (c->n_out && get_real(c, c->out_vrs, (size_t)c->n_out, c->out_values) > 1)
                return 1;
        }
    }
    return 0;
}
