/* A minimal C importer of the FMU library, for the lifetime test (tests/conformance_lifetime.rs)
 * and the on-demand sanitizer / valgrind runs (scripts/sanitize):
 *
 *   fmu_host LIBRARY GUID RESOURCE_URI LOADS CYCLES STEPS
 *
 * loads LIBRARY with dlopen LOADS times; each time it runs CYCLES instantiate / setup /
 * initialize / STEPS steps / get+serialize+deserialize+free FMU state / terminate / free
 * cycles, then dlclose. Prints "rss_kb <load> <kB> unloaded|still-loaded" after each load and
 * "ok" at the end; any
 * unexpected status is printed and ends the run with exit code 1. The logger formats with
 * vsnprintf, as a C importer does, and counts error messages. With FMU_HOST_LEAK=1 in the
 * environment the first FMU state is never freed: the sanitizer self-test of scripts/sanitize. */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status;
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

static int errors;

static void logger(void *env, const char *name, fmi2Status status, const char *category, const char *format, ...) {
    char buffer[4096];
    va_list args;
    (void)env;
    va_start(args, format);
    vsnprintf(buffer, sizeof buffer, format, args);
    va_end(args);
    if (status >= 3) {
        errors++;
        fprintf(stderr, "[%s %s] %s\n", name, category, buffer);
    }
}

static long rss_kb(void) {
    long pages = 0, resident = 0;
    FILE *f = fopen("/proc/self/statm", "r");
    if (!f) return -1;
    if (fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = -1;
    fclose(f);
    return resident * 4;
}

#define LOAD(name) name = dlsym(lib, #name); if (!name) { fprintf(stderr, "missing %s\n", #name); return 1; }
#define CHECK(call) do { fmi2Status s_ = (call); if (s_ > 1) { fprintf(stderr, "%s returned %d\n", #call, s_); return 1; } } while (0)

int main(int argc, char **argv) {
    if (argc != 7) {
        fprintf(stderr, "usage: %s LIBRARY GUID RESOURCE_URI LOADS CYCLES STEPS\n", argv[0]);
        return 2;
    }
    const char *path = argv[1], *guid = argv[2], *uri = argv[3];
    int loads = atoi(argv[4]), cycles = atoi(argv[5]), steps = atoi(argv[6]);
    fmi2CallbackFunctions callbacks = {logger, NULL, NULL, NULL, NULL};
    int leak = getenv("FMU_HOST_LEAK") != NULL;
    for (int load = 0; load < loads; load++) {
        void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
        if (!lib) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 1; }
        fmi2Component (*fmi2Instantiate)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *, int, int);
        void (*fmi2FreeInstance)(fmi2Component);
        fmi2Status (*fmi2SetupExperiment)(fmi2Component, int, double, double, int, double);
        fmi2Status (*fmi2EnterInitializationMode)(fmi2Component), (*fmi2ExitInitializationMode)(fmi2Component);
        fmi2Status (*fmi2Terminate)(fmi2Component);
        fmi2Status (*fmi2DoStep)(fmi2Component, double, double, int);
        fmi2Status (*fmi2GetReal)(fmi2Component, const fmi2ValueReference *, size_t, double *);
        fmi2Status (*fmi2GetFMUstate)(fmi2Component, fmi2FMUstate *), (*fmi2FreeFMUstate)(fmi2Component, fmi2FMUstate *);
        fmi2Status (*fmi2SetFMUstate)(fmi2Component, fmi2FMUstate);
        fmi2Status (*fmi2SerializedFMUstateSize)(fmi2Component, fmi2FMUstate, size_t *);
        fmi2Status (*fmi2SerializeFMUstate)(fmi2Component, fmi2FMUstate, char *, size_t);
        fmi2Status (*fmi2DeSerializeFMUstate)(fmi2Component, const char *, size_t, fmi2FMUstate *);
        LOAD(fmi2Instantiate) LOAD(fmi2FreeInstance) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
        LOAD(fmi2ExitInitializationMode) LOAD(fmi2Terminate) LOAD(fmi2DoStep) LOAD(fmi2GetReal) LOAD(fmi2GetFMUstate)
        LOAD(fmi2FreeFMUstate) LOAD(fmi2SetFMUstate) LOAD(fmi2SerializedFMUstateSize) LOAD(fmi2SerializeFMUstate)
        LOAD(fmi2DeSerializeFMUstate)
        for (int cycle = 0; cycle < cycles; cycle++) {
            fmi2Component c = fmi2Instantiate("host", 1, guid, uri, &callbacks, 0, 0);
            if (!c) { fprintf(stderr, "fmi2Instantiate failed\n"); return 1; }
            CHECK(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0));
            CHECK(fmi2EnterInitializationMode(c));
            CHECK(fmi2ExitInitializationMode(c));
            double t = 0.0, x[4];
            fmi2ValueReference vr[4] = {0, 0, 0, 0};
            for (int k = 0; k < steps; k++, t += 1e-3) CHECK(fmi2DoStep(c, t, 1e-3, 1));
            fmi2FMUstate state = NULL, copy = NULL;
            size_t size = 0;
            CHECK(fmi2GetFMUstate(c, &state));
            CHECK(fmi2SerializedFMUstateSize(c, state, &size));
            char *bytes = malloc(size);
            CHECK(fmi2SerializeFMUstate(c, state, bytes, size));
            CHECK(fmi2DeSerializeFMUstate(c, bytes, size, &copy));
            free(bytes);
            CHECK(fmi2SetFMUstate(c, copy));
            CHECK(fmi2FreeFMUstate(c, &copy));
            if (leak && load == 0 && cycle == 0) state = NULL; /* deliberately lost */
            CHECK(fmi2FreeFMUstate(c, &state));
            /* An illegal call and a bad argument: logged errors, nothing else. */
            if (fmi2EnterInitializationMode(c) != 3 || fmi2GetReal(c, NULL, 4, x) != 3) { fprintf(stderr, "not refused\n"); return 1; }
            (void)vr;
            CHECK(fmi2Terminate(c));
            fmi2FreeInstance(c);
        }
        if (dlclose(lib) != 0) { fprintf(stderr, "dlclose: %s\n", dlerror()); return 1; }
        /* Really unmapped? RTLD_NOLOAD finds the library only if it is still loaded. */
        void *still = dlopen(path, RTLD_NOW | RTLD_NOLOAD);
        if (still) dlclose(still);
        printf("rss_kb %d %ld %s\n", load, rss_kb(), still ? "still-loaded" : "unloaded");
        fflush(stdout);
    }
    if (errors != 2 * loads * cycles) { fprintf(stderr, "%d error messages, expected %d\n", errors, 2 * loads * cycles); return 1; }
    printf("ok\n");
    return 0;
}
