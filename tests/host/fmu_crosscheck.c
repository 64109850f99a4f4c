/* A minimal portable FMI 2.0 co-simulation importer for the cross-platform test
 * (tests/python/test_platforms.py): a dumb executor of a scenario file, without any
 * floating-point arithmetic. Reals travel as 16-hex-digit IEEE-754 bit patterns both ways.
 *
 *   fmu_crosscheck SCENARIO            (results on stdout, one line per "record")
 *
 * Scenario lines, executed in order:
 *   library PATH | guid GUID | uri URI | name NAME      settings (the rest of the line)
 *   instantiate                                          fmi2Instantiate (co-simulation)
 *   setup TOL START STOP                                 fmi2SetupExperiment; STOP "-": undefined
 *   init | exit | terminate                              Enter/ExitInitializationMode, Terminate
 *   set r|i|b VR VALUE                                   one fmi2SetReal/Integer/Boolean
 *   out r|i|b VR                                         declare an output (in record order)
 *   record                                               get every output, print one line
 *   step T H                                             fmi2DoStep(T, H, fmi2True)
 * Outputs print as hex bit patterns (reals) or decimals (integers, booleans). Any status other
 * than fmi2OK or fmi2Warning ends the run with exit code 1; warnings are printed to stderr. */
#include <inttypes.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif

typedef void *fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status; /* fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending */
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

static fmi2Component (*fmi2Instantiate)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *, int, int);
static void (*fmi2FreeInstance)(fmi2Component);
static fmi2Status (*fmi2SetupExperiment)(fmi2Component, int, double, double, int, double);
static fmi2Status (*fmi2EnterInitializationMode)(fmi2Component);
static fmi2Status (*fmi2ExitInitializationMode)(fmi2Component);
static fmi2Status (*fmi2Terminate)(fmi2Component);
static fmi2Status (*fmi2DoStep)(fmi2Component, double, double, int);
static fmi2Status (*fmi2SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const double *);
static fmi2Status (*fmi2SetInteger)(fmi2Component, const fmi2ValueReference *, size_t, const int *);
static fmi2Status (*fmi2SetBoolean)(fmi2Component, const fmi2ValueReference *, size_t, const int *);
static fmi2Status (*fmi2GetReal)(fmi2Component, const fmi2ValueReference *, size_t, double *);
static fmi2Status (*fmi2GetInteger)(fmi2Component, const fmi2ValueReference *, size_t, int *);
static fmi2Status (*fmi2GetBoolean)(fmi2Component, const fmi2ValueReference *, size_t, int *);

#define MAX_OUTPUTS 256
static char out_type[MAX_OUTPUTS];
static fmi2ValueReference out_vr[MAX_OUTPUTS];
static int n_out;
static char library[4096], guid[256], uri[4096], name[256] = "crosscheck";
static fmi2Component c;
static const char *statuses[] = {"fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"};

static void fail(const char *what) {
    fprintf(stderr, "fmu_crosscheck: %s\n", what);
    exit(1);
}

static void check(fmi2Status status, const char *call) {
    if (status == 0) return;
    fprintf(stderr, "fmu_crosscheck: %s returned %s\n", call, status >= 0 && status <= 5 ? statuses[status] : "?");
    if (status != 1) exit(1);
}

static void logger(void *env, const char *instance, fmi2Status status, const char *category, const char *format, ...) {
    char buffer[4096];
    va_list args;
    (void)env;
    if (status < 1) return;
    va_start(args, format);
    vsnprintf(buffer, sizeof buffer, format, args);
    va_end(args);
    fprintf(stderr, "[%s %s %s] %s\n", instance ? instance : "?", statuses[status <= 5 ? status : 5], category ? category : "", buffer);
}

static double real_of(const char *hex) {
    uint64_t bits = strtoull(hex, NULL, 16);
    double x;
    memcpy(&x, &bits, sizeof x);
    return x;
}

#ifdef _WIN32
static void *open_library(const char *path) {
    wchar_t wide[4096];
    if (!MultiByteToWideChar(CP_UTF8, 0, path, -1, wide, 4096)) return NULL;
    return (void *)LoadLibraryW(wide);
}
static void *symbol(void *lib, const char *sym) { return (void *)GetProcAddress((HMODULE)lib, sym); }
static void load_error(void) { fprintf(stderr, "fmu_crosscheck: LoadLibraryW %s: error %lu\n", library, (unsigned long)GetLastError()); }
#else
static void *open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(void *lib, const char *sym) { return dlsym(lib, sym); }
static void load_error(void) { fprintf(stderr, "fmu_crosscheck: dlopen: %s\n", dlerror()); }
#endif

#define LOAD(f) do { *(void **)&f = symbol(lib, #f); if (!f) fail("missing export " #f); } while (0)

static void load(void) {
    void *lib = open_library(library);
    if (!lib) {
        load_error();
        exit(1);
    }
    LOAD(fmi2Instantiate); LOAD(fmi2FreeInstance); LOAD(fmi2SetupExperiment);
    LOAD(fmi2EnterInitializationMode); LOAD(fmi2ExitInitializationMode); LOAD(fmi2Terminate);
    LOAD(fmi2DoStep); LOAD(fmi2SetReal); LOAD(fmi2SetInteger); LOAD(fmi2SetBoolean);
    LOAD(fmi2GetReal); LOAD(fmi2GetInteger); LOAD(fmi2GetBoolean);
}

static void instantiate(void) {
    static fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    load();
    c = fmi2Instantiate(name, 1, guid, uri, &callbacks, 0, 0);
    if (!c) fail("fmi2Instantiate failed");
}

static void set(char type, fmi2ValueReference vr, const char *value) {
    int i = atoi(value);
    double x = type == 'r' ? real_of(value) : 0;
    if (type == 'r') check(fmi2SetReal(c, &vr, 1, &x), "fmi2SetReal");
    else if (type == 'i') check(fmi2SetInteger(c, &vr, 1, &i), "fmi2SetInteger");
    else if (type == 'b') check(fmi2SetBoolean(c, &vr, 1, &i), "fmi2SetBoolean");
    else fail("set: type must be r, i or b");
}

static void record(void) {
    for (int k = 0; k < n_out; k++) {
        double x;
        uint64_t bits;
        int i;
        if (out_type[k] == 'r') {
            check(fmi2GetReal(c, &out_vr[k], 1, &x), "fmi2GetReal");
            memcpy(&bits, &x, sizeof bits);
            printf(k ? " %016" PRIx64 : "%016" PRIx64, bits);
        } else {
            check(out_type[k] == 'i' ? fmi2GetInteger(c, &out_vr[k], 1, &i) : fmi2GetBoolean(c, &out_vr[k], 1, &i),
                  out_type[k] == 'i' ? "fmi2GetInteger" : "fmi2GetBoolean");
            printf(k ? " %d" : "%d", i);
        }
    }
    printf("\n");
}

/* Copy the rest of the line after the keyword (without the line end) into dst. */
static void setting(char *dst, size_t size, const char *line, size_t keyword) {
    size_t n = strcspn(line + keyword, "\r\n");
    if (n >= size) fail("setting too long");
    memcpy(dst, line + keyword, n);
    dst[n] = 0;
}

static void execute(const char *line) {
    char a[64], b[64], d[64], type;
    unsigned vr;
    if (!strncmp(line, "library ", 8)) setting(library, sizeof library, line, 8);
    else if (!strncmp(line, "guid ", 5)) setting(guid, sizeof guid, line, 5);
    else if (!strncmp(line, "uri ", 4)) setting(uri, sizeof uri, line, 4);
    else if (!strncmp(line, "name ", 5)) setting(name, sizeof name, line, 5);
    else if (!strncmp(line, "instantiate", 11)) instantiate();
    else if (sscanf(line, "setup %63s %63s %63s", a, b, d) == 3)
        check(fmi2SetupExperiment(c, 1, real_of(a), real_of(b), d[0] != '-', d[0] == '-' ? 0 : real_of(d)),
              "fmi2SetupExperiment");
    else if (!strncmp(line, "init", 4)) check(fmi2EnterInitializationMode(c), "fmi2EnterInitializationMode");
    else if (!strncmp(line, "exit", 4)) check(fmi2ExitInitializationMode(c), "fmi2ExitInitializationMode");
    else if (!strncmp(line, "terminate", 9)) check(fmi2Terminate(c), "fmi2Terminate");
    else if (sscanf(line, "set %c %u %63s", &type, &vr, a) == 3) set(type, vr, a);
    else if (sscanf(line, "out %c %u", &type, &vr) == 2) {
        if (n_out == MAX_OUTPUTS) fail("too many outputs");
        out_type[n_out] = type;
        out_vr[n_out++] = vr;
    } else if (!strncmp(line, "record", 6)) record();
    else if (sscanf(line, "step %63s %63s", a, b) == 2) check(fmi2DoStep(c, real_of(a), real_of(b), 1), "fmi2DoStep");
    else if (line[0] != '\n' && line[0] != '\r' && line[0] != '#') fail(line);
}

int main(int argc, char **argv) {
    char line[8192];
    FILE *f;
    if (argc != 2) {
        fprintf(stderr, "usage: %s SCENARIO\n", argv[0]);
        return 2;
    }
    f = fopen(argv[1], "r");
    if (!f) fail("cannot open the scenario");
    while (fgets(line, sizeof line, f)) execute(line);
    fclose(f);
    if (c) fmi2FreeInstance(c);
    return fflush(stdout) == 0 ? 0 : 1;
}
