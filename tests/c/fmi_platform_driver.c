/* Runs one fixed scenario on an FMU binary of any platform and prints the trajectory, so that
 * tests/interchange/test_cross_platform.py can compare the Windows DLL (run under wine) with the Linux .so.
 * An FMI 3.0 binary (one that exports fmi3GetVersion) runs through FMI 3.0 Co-Simulation, any
 * other through FMI 2.0 Co-Simulation: the same scenario through either standard's calls.
 *
 *     fmi_platform_driver <binary> <guid> <n_steps> <step_size> <inputs> <outputs>
 *
 * <inputs>:  comma-separated vr:first:second, a Real input held at `first` for the first half
 *            of the steps and at `second` for the rest (so fmi2SetReal mid-run is exercised too);
 * <outputs>: comma-separated value references of the Real outputs to print.
 *
 * Output: "version <fmi2GetVersion> <fmi2GetTypesPlatform>" (FMI 3.0: "version <fmi3GetVersion>"),
 * then one line per communication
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

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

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
    fmi3GetVersionTYPE *getVersion;
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *freeInstance;
    fmi3EnterInitializationModeTYPE *enterInitializationMode;
    fmi3ExitInitializationModeTYPE *exitInitializationMode;
    fmi3TerminateTYPE *terminate;
    fmi3SetFloat64TYPE *setFloat64;
    fmi3GetFloat64TYPE *getFloat64;
    fmi3DoStepTYPE *doStep;
} fmi3_api;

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

static void log_message3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    (void)env;
    (void)status;
    fprintf(stderr, "[FMU %s] %s\n", category ? category : "?", message ? message : "");
}

/* Wrappers rather than calloc/free themselves: on Windows those come from a DLL, and the address of
 * an imported function is not a constant that can initialize the callback table. */
static void *allocate(size_t n, size_t size) { return calloc(n, size); }
static void release(void *p) { free(p); }

static const fmi2CallbackFunctions callbacks = {log_message, allocate, release, NULL, NULL};

static void *open_library(const char *path)
{
    void *library;
#if defined(_WIN32)
    library = (void *)LoadLibraryA(path);
    if (!library) die("LoadLibrary(%s) failed with error %lu", path, (unsigned long)GetLastError());
#else
    library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!library) die("dlopen(%s): %s", path, dlerror());
#endif
    return library;
}

/* ISO C has no conversion between object and function pointers; both loaders hand back bytes that
 * are the function's address, so they are copied. Returns 0 when the library does not export it. */
static int find(void *library, const char *name, void *function_pointer, size_t size)
{
#if defined(_WIN32)
    FARPROC symbol = GetProcAddress((HMODULE)library, name);
#else
    void *symbol = dlsym(library, name);
#endif
    if (!symbol) return 0;
    if (size != sizeof symbol) die("function pointers of unexpected size");
    memcpy(function_pointer, &symbol, size);
    return 1;
}
#define LOAD(api, member, name) \
    if (!find(library, (name), (void *)&(api)->member, sizeof (api)->member)) die("%s is not exported", (name))

static void load_fmi2(void *library, fmi2_api *api)
{
    LOAD(api, getVersion, "fmi2GetVersion");
    LOAD(api, getTypesPlatform, "fmi2GetTypesPlatform");
    LOAD(api, instantiate, "fmi2Instantiate");
    LOAD(api, freeInstance, "fmi2FreeInstance");
    LOAD(api, setupExperiment, "fmi2SetupExperiment");
    LOAD(api, enterInitializationMode, "fmi2EnterInitializationMode");
    LOAD(api, exitInitializationMode, "fmi2ExitInitializationMode");
    LOAD(api, terminate, "fmi2Terminate");
    LOAD(api, setReal, "fmi2SetReal");
    LOAD(api, getReal, "fmi2GetReal");
    LOAD(api, doStep, "fmi2DoStep");
}

static void load_fmi3(void *library, fmi3_api *api)
{
    LOAD(api, getVersion, "fmi3GetVersion");
    LOAD(api, instantiate, "fmi3InstantiateCoSimulation");
    LOAD(api, freeInstance, "fmi3FreeInstance");
    LOAD(api, enterInitializationMode, "fmi3EnterInitializationMode");
    LOAD(api, exitInitializationMode, "fmi3ExitInitializationMode");
    LOAD(api, terminate, "fmi3Terminate");
    LOAD(api, setFloat64, "fmi3SetFloat64");
    LOAD(api, getFloat64, "fmi3GetFloat64");
    LOAD(api, doStep, "fmi3DoStep");
}

static void ok(int status, const char *call)
{
    if (status != 0) die("%s returned status %d", call, status); /* fmi2OK and fmi3OK are 0 */
}
#define OK(call) ok((int)(call), #call)

/* One instance of either standard, and the calls the scenario makes, each through its standard. */
typedef struct {
    int fmi3;
    fmi2_api v2;
    fmi3_api v3;
    fmi2Component c2;
    fmi3Instance c3;
} fmu;

static void start(fmu *f, void *library, const char *guid, double stop)
{
    f->fmi3 = find(library, "fmi3GetVersion", (void *)&f->v3.getVersion, sizeof f->v3.getVersion);
    if (f->fmi3) {
        load_fmi3(library, &f->v3);
        printf("version %s\n", f->v3.getVersion());
        f->c3 = f->v3.instantiate("platform", guid, NULL, fmi3False, fmi3False, fmi3False, fmi3False, NULL, 0,
                                  NULL, log_message3, NULL);
        if (!f->c3) die("fmi3InstantiateCoSimulation returned NULL");
        OK(f->v3.enterInitializationMode(f->c3, fmi3False, 0.0, 0.0, fmi3True, stop));
        return;
    }
    load_fmi2(library, &f->v2);
    printf("version %s %s\n", f->v2.getVersion(), f->v2.getTypesPlatform());
    f->c2 = f->v2.instantiate("platform", fmi2CoSimulation, guid, "", &callbacks, fmi2False, fmi2False);
    if (!f->c2) die("fmi2Instantiate returned NULL");
    OK(f->v2.setupExperiment(f->c2, fmi2False, 0.0, 0.0, fmi2True, stop));
    OK(f->v2.enterInitializationMode(f->c2));
}

static void exit_initialization(fmu *f)
{
    if (f->fmi3) OK(f->v3.exitInitializationMode(f->c3));
    else OK(f->v2.exitInitializationMode(f->c2));
}

static void set_reals(fmu *f, const fmi2ValueReference *vr, size_t n, const double *values)
{
    if (f->fmi3) OK(f->v3.setFloat64(f->c3, vr, n, values, n));
    else OK(f->v2.setReal(f->c2, vr, n, values));
}

static void get_reals(fmu *f, const fmi2ValueReference *vr, size_t n, double *values)
{
    if (f->fmi3) OK(f->v3.getFloat64(f->c3, vr, n, values, n));
    else OK(f->v2.getReal(f->c2, vr, n, values));
}

static void do_step(fmu *f, double t, double h)
{
    fmi3Boolean event = fmi3False, terminate = fmi3False, early = fmi3False;
    fmi3Float64 reached = t;
    if (!f->fmi3) {
        OK(f->v2.doStep(f->c2, t, h, fmi2True));
        return;
    }
    OK(f->v3.doStep(f->c3, t, h, fmi3True, &event, &terminate, &early, &reached));
    if (event || early || reached != t + h) die("fmi3DoStep at t = %.17g did not complete the step", t);
}

static void finish(fmu *f)
{
    if (f->fmi3) {
        OK(f->v3.terminate(f->c3));
        f->v3.freeInstance(f->c3);
    } else {
        OK(f->v2.terminate(f->c2));
        f->v2.freeInstance(f->c2);
    }
}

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
    fmu f;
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

    memset(&f, 0, sizeof f);
    start(&f, open_library(argv[1]), argv[2], stop);
    set_reals(&f, s.input_vr, s.n_inputs, s.first);
    exit_initialization(&f);
    get_reals(&f, s.output_vr, s.n_outputs, y);
    print_row(0.0, y, s.n_outputs);
    for (k = 0; k < n_steps; k++) {
        if (k == n_steps / 2) set_reals(&f, s.input_vr, s.n_inputs, s.second);
        /* k * h, not a running sum: the communication points are the same numbers on every platform */
        do_step(&f, (double)k * h, h);
        get_reals(&f, s.output_vr, s.n_outputs, y);
        print_row((double)(k + 1) * h, y, s.n_outputs);
    }
    finish(&f);
    return 0;
}
