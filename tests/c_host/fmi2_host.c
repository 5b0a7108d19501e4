/* A minimal FMI 2.0 co-simulation host in C, for testing our FMUs outside Python.
 *
 *   fmi2_host LIBPYTHON FMU_DIR MODEL_IDENTIFIER GUID STOP STEP OUT_VRS START_VR=VALUE...
 *
 * LIBPYTHON is loaded first with RTLD_GLOBAL: a pythonfmu binary is not linked against
 * libpython and needs its symbols in the process. FMU_DIR is the unpacked FMU. OUT_VRS is a
 * comma-separated list of value references; one CSV row (time, values) is printed per step.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Boolean;
typedef int fmi2Status;
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*Instantiate)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *,
                                     fmi2Boolean, fmi2Boolean);
typedef fmi2Status (*Setup)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
typedef fmi2Status (*Mode)(fmi2Component);
typedef fmi2Status (*SetGetReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef void (*Free)(fmi2Component);

static void logger(void *env, const char *name, fmi2Status status, const char *category, const char *fmt, ...) {
    va_list args;
    va_start(args, fmt);
    fprintf(stderr, "[%s %d] ", name, status);
    vfprintf(stderr, fmt, args);
    fprintf(stderr, "\n");
    va_end(args);
}

static void *symbol(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) { fprintf(stderr, "missing %s\n", name); exit(3); }
    return f;
}

#define CHECK(call) do { if ((call) > 1) { fprintf(stderr, "%s failed\n", #call); return 4; } } while (0)

int main(int argc, char **argv) {
    if (argc < 8) { fprintf(stderr, "usage: see the header of fmi2_host.c\n"); return 2; }
    if (!dlopen(argv[1], RTLD_NOW | RTLD_GLOBAL)) { fprintf(stderr, "%s\n", dlerror()); return 3; }
    char path[4096], uri[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", argv[2], argv[3]);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 3; }
    snprintf(uri, sizeof uri, "file://%s/resources", argv[2]);
    double stop = atof(argv[5]), h = atof(argv[6]);

    fmi2ValueReference out[64];
    size_t n_out = 0;
    for (char *tok = strtok(argv[7], ","); tok && n_out < 64; tok = strtok(NULL, ",")) out[n_out++] = atoi(tok);

    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = ((Instantiate)symbol(lib, "fmi2Instantiate"))("host", 1, argv[4], uri, &cb, 0, 0);
    if (!c) { fprintf(stderr, "fmi2Instantiate failed\n"); return 4; }
    CHECK(((Setup)symbol(lib, "fmi2SetupExperiment"))(c, 0, 0.0, 0.0, 1, stop));
    SetGetReal set_real = (SetGetReal)symbol(lib, "fmi2SetReal");
    SetGetReal get_real = (SetGetReal)symbol(lib, "fmi2GetReal");
    for (int i = 8; i < argc; i++) {
        fmi2ValueReference vr = atoi(strtok(argv[i], "="));
        fmi2Real value = atof(strtok(NULL, "="));
        CHECK(set_real(c, &vr, 1, &value));
    }
    CHECK(((Mode)symbol(lib, "fmi2EnterInitializationMode"))(c));
    CHECK(((Mode)symbol(lib, "fmi2ExitInitializationMode"))(c));
    DoStep do_step = (DoStep)symbol(lib, "fmi2DoStep");
    fmi2Real values[64];
    long steps = (long)(stop / h + 0.5);
    for (long k = 0; k < steps; k++) {
        CHECK(do_step(c, k * h, h, 1));
        CHECK(get_real(c, out, n_out, values));
        printf("%.17g", (k + 1) * h);
        for (size_t i = 0; i < n_out; i++) printf(",%.17g", values[i]);
        printf("\n");
    }
    CHECK(((Mode)symbol(lib, "fmi2Terminate"))(c));
    ((Free)symbol(lib, "fmi2FreeInstance"))(c);
    return 0;
}
