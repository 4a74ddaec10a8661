/* Runs one fixed scenario on an FMU binary of any platform and prints the trajectory, so that
 * tests/interchange/test_cross_platform.py can compare the Windows DLL (run under wine) with the Linux .so.
 *
 *     fmi_platform_driver <binary> <guid> <n_steps> <step_size> <inputs> <outputs>
 *
 * <inputs>:  comma-separated vr:first:second, a Real input held at `first` for the first half
 *            of the steps and at `second` for the rest (so fmi2SetReal mid-run is exercised too);
 * <outputs>: comma-separated value references of the Real outputs to print.
 *
 * Output: "version <fmi2GetVersion> <fmi2GetTypesPlatform>", then one line per communication
 * point, "t y1 y2 ...", every number as %.17g so that no digit is lost in the comparison. Any FMI
 * call that does not return fmi2OK ends the run with exit code 1. The same source compiles with
 * LoadLibrary/GetProcAddress on Windows and with dlopen/dlsym elsewhere. */
#if !defined(_WIN32)
#define _POSIX_C_SOURCE 200809L
#endif

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(_WIN32)
#include <windows.h>
#else
#include <dlfcn.h>
#endif

#include "fmi2Functions.h"

#define MAX_VARIABLES 256

typedef struct {
    fmi2GetVersionTYPE *getVersion;
    fmi2GetTypesPlatformTYPE *getTypesPlatform;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *freeInstance;
    fmi2SetupExperimentTYPE *setupExperiment;
    fmi2EnterInitializationModeTYPE *enterInitializationMode;
    fmi2ExitInitializationModeTYPE *exitInitializationMode;
    fmi2TerminateTYPE *terminate;
    fmi2SetRealTYPE *setReal;
    fmi2GetRealTYPE *getReal;
    fmi2DoStepTYPE *doStep;
} fmi2_api;

typedef struct {
    size_t n_inputs, n_outputs;
    fmi2ValueReference input_vr[MAX_VARIABLES], output_vr[MAX_VARIABLES];
    fmi2Real first[MAX_VARIABLES], second[MAX_VARIABLES];
} scenario;

static void die(const char *format, ...)
{
    va_list args;
    fputs("fmi_platform_driver: ", stderr);
    va_start(args, format);
    vfprintf(stderr, format, args);
    va_end(args);
    fputc('\n', stderr);
    exit(1);
}

static void log_message(fmi2ComponentEnvironment env, fmi2String instance_name, fmi2Status status,
                        fmi2String category, fmi2String message, ...)
{
    va_list args;
    (void)env;
    (void)status;
    fprintf(stderr, "[FMU %s %s] ", instance_name ? instance_name : "?", category ? category : "?");
    va_start(args, message);
    vfprintf(stderr, message ? message : "", args);
    va_end(args);
    fputc('\n', stderr);
}

/* Wrappers rather than calloc/free themselves: on Windows those come from a DLL, and the address of
 * an imported function is not a constant that can initialize the callback table. */
static void *allocate(size_t n, size_t size) { return calloc(n, size); }
static void release(void *p) { free(p); }

static const fmi2CallbackFunctions callbacks = {log_message, allocate, release, NULL, NULL};

/* ISO C has no conversion between object and function pointers; both loaders hand back bytes that
 * are the function's address, so they are copied. */
static void load(void *library, const char *name, void *function_pointer, size_t size)
{
#if defined(_WIN32)
    FARPROC symbol = GetProcAddress((HMODULE)library, name);
#else
    void *symbol = dlsym(library, name);
#endif
    if (!symbol) die("%s is not exported", name);
    if (size != sizeof symbol) die("function pointers of unexpected size");
    memcpy(function_pointer, &symbol, size);
}
#define LOAD(member, name) load(library, (name), (void *)&api->member, sizeof api->member)

static void load_api(const char *path, fmi2_api *api)
{
    void *library;
#if defined(_WIN32)
    library = (void *)LoadLibraryA(path);
    if (!library) die("LoadLibrary(%s) failed with error %lu", path, (unsigned long)GetLastError());
#else
    library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!library) die("dlopen(%s): %s", path, dlerror());
#endif
    LOAD(getVersion, "fmi2GetVersion");
    LOAD(getTypesPlatform, "fmi2GetTypesPlatform");
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(freeInstance, "fmi2FreeInstance");
    LOAD(setupExperiment, "fmi2SetupExperiment");
    LOAD(enterInitializationMode, "fmi2EnterInitializationMode");
    LOAD(exitInitializationMode, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(setReal, "fmi2SetReal");
    LOAD(getReal, "fmi2GetReal");
    LOAD(doStep, "fmi2DoStep");
}

static void ok(fmi2Status status, const char *call)
{
    if (status != fmi2OK) die("%s returned status %d", call, (int)status);
}
#define OK(call) ok((call), #call)

static fmi2ValueReference parse_vr(const char *text, char **end)
{
    unsigned long v = strtoul(text, end, 10);
    if (*end == text || v > 0xffffffffUL) die("bad value reference in \"%s\"", text);
    return (fmi2ValueReference)v;
}

static double parse_real(const char *text, char **end)
{
    double v = strtod(text, end);
    if (*end == text) die("bad number in \"%s\"", text);
    return v;
}

static void parse_inputs(const char *text, scenario *s)
{
    char *end = NULL;
    while (*text) {
        if (s->n_inputs == MAX_VARIABLES) die("more than %d inputs", MAX_VARIABLES);
        s->input_vr[s->n_inputs] = parse_vr(text, &end);
        if (*end != ':') die("inputs are vr:first:second, got \"%s\"", text);
        s->first[s->n_inputs] = parse_real(end + 1, &end);
        if (*end != ':') die("inputs are vr:first:second, got \"%s\"", text);
        s->second[s->n_inputs] = parse_real(end + 1, &end);
        s->n_inputs++;
        if (*end == ',') end++;
        else if (*end) die("unexpected \"%s\" in the inputs", end);
        text = end;
    }
}

static void parse_outputs(const char *text, scenario *s)
{
    char *end = NULL;
    while (*text) {
        if (s->n_outputs == MAX_VARIABLES) die("more than %d outputs", MAX_VARIABLES);
        s->output_vr[s->n_outputs++] = parse_vr(text, &end);
        if (*end == ',') end++;
        else if (*end) die("unexpected \"%s\" in the outputs", end);
        text = end;
    }
    if (s->n_outputs == 0) die("no outputs to print");
}

static void print_row(double t, const double *y, size_t n)
{
    size_t i;
    printf("%.17g", t);
    for (i = 0; i < n; i++) printf(" %.17g", y[i]);
    putchar('\n');
}

int main(int argc, char **argv)
{
    static scenario s;
    static double y[MAX_VARIABLES];
    fmi2_api api;
    fmi2Component c;
    char *end = NULL;
    long n_steps, k;
    double h, stop;

    if (argc != 7) {
        fprintf(stderr, "usage: %s <binary> <guid> <n_steps> <step_size> <vr:first:second,...> <vr,...>\n",
                argc > 0 ? argv[0] : "fmi_platform_driver");
        return 2;
    }
    n_steps = strtol(argv[3], &end, 10);
    if (*end || n_steps < 2) die("bad number of steps \"%s\"", argv[3]);
    h = parse_real(argv[4], &end);
    if (*end || !(h > 0.0)) die("bad step size \"%s\"", argv[4]);
    parse_inputs(argv[5], &s);
    parse_outputs(argv[6], &s);
    stop = (double)n_steps * h;

    load_api(argv[1], &api);
    printf("version %s %s\n", api.getVersion(), api.getTypesPlatform());
    c = api.instantiate("platform", fmi2CoSimulation, argv[2], "", &callbacks, fmi2False, fmi2False);
    if (!c) die("fmi2Instantiate returned NULL");
    OK(api.setupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, stop));
    OK(api.enterInitializationMode(c));
    OK(api.setReal(c, s.input_vr, s.n_inputs, s.first));
    OK(api.exitInitializationMode(c));
    OK(api.getReal(c, s.output_vr, s.n_outputs, y));
    print_row(0.0, y, s.n_outputs);
    for (k = 0; k < n_steps; k++) {
        if (k == n_steps / 2) OK(api.setReal(c, s.input_vr, s.n_inputs, s.second));
        /* k * h, not a running sum: the communication points are the same numbers on every platform */
        OK(api.doStep(c, (double)k * h, h, fmi2True));
        OK(api.getReal(c, s.output_vr, s.n_outputs, y));
        print_row((double)(k + 1) * h, y, s.n_outputs);
    }
    OK(api.terminate(c));
    api.freeInstance(c);
    return 0;
}
