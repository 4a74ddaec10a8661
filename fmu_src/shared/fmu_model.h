/* The contract between a model and the layer that exposes it through an FMI interface.
 *
 * Nothing here depends on an FMI version: the layer's core (shared/fmu_instance.c), under the API shim
 * of each standard and interface, calls the model through this header only, without a line of code per
 * model.
 *
 * A model is data plus functions. The data (variable table, section sizes, token) is generated from
 * modelDescription/<Model>.toml into <Model>_variables.c as fmu_model_definition. The functions are
 * written by hand in the model's physics file (for example fmu_src/models/<Model>.c), under the fixed
 * names below, with the model's own types: its parameters, inputs and outputs structs, generated into
 * <Model>_variables.h, and its derived data, a struct model_derived that the physics file defines.
 * The generated header declares their prototypes, so the compiler checks every definition. A binary
 * holds one model, so the fixed names never meet another model's, and they are hidden as all here is.
 *
 * The physics file ends with its table model_hooks, which lists its derived data's size and its
 * functions. The struct tags model_parameters, model_inputs, model_outputs and model_derived are the
 * same for every model (the generated typedefs, such as Ship3DOF_parameters, name them): the
 * function types below are therefore exactly those of the model's functions, and the layer calls each
 * through a pointer of its own type, never through a cast. The layer never looks inside a section: it
 * reaches a variable through its section and byte offset, so it has no model-specific branches.
 *
 * Optional functions are those a model does without: it leaves them out of its model_hooks (a NULL
 * member), and the layer then does what the comment of each says. A model defines either derivatives
 * (a solver integrates them) or advance (the model moves its own state), as its TOML's integration
 * says. */
#ifndef FMU_MODEL_H
#define FMU_MODEL_H

#include <stddef.h>

/* Everything declared below is internal to the FMU binary; only the FMI functions are exported,
 * also when a tool rebuilds the binary from sources/ without -fvisibility=hidden. */
#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility push(hidden)
#endif

typedef enum { FMU_REAL, FMU_INTEGER, FMU_BOOLEAN } fmu_type;
typedef enum { FMU_PARAMETER, FMU_INPUT, FMU_OUTPUT, FMU_LOCAL } fmu_causality;
typedef enum { FMU_FIXED, FMU_TUNABLE, FMU_DISCRETE, FMU_CONTINUOUS } fmu_variability;
typedef enum { FMU_INITIAL_NONE, FMU_INITIAL_EXACT, FMU_INITIAL_CALCULATED } fmu_initial;

/* Where a variable lives inside an instance's data block. */
typedef enum {
    FMU_SECTION_SOLVER,     /* fmu_solver_settings: common to every FMU */
    FMU_SECTION_PARAMETERS, /* struct model_parameters */
    FMU_SECTION_INPUTS,     /* struct model_inputs */
    FMU_SECTION_STATES,     /* double[n_states], the integrated state vector */
    FMU_SECTION_OUTPUTS,    /* struct model_outputs: outputs computed from the state */
    FMU_SECTION_COUNT,      /* the sections of the data block */
    /* der(x): not kept in the data block but computed from the state when read, at offset i * sizeof(double)
     * for state i (the variables Model Exchange adds) */
    FMU_SECTION_DERIVATIVES = FMU_SECTION_COUNT
} fmu_section;

typedef struct {
    const char *name;
    unsigned int value_reference;
    fmu_type type;
    fmu_causality causality;
    fmu_variability variability;
    fmu_initial initial;
    fmu_section section;
    size_t offset;
    double start;
    double min, max; /* inclusive bounds; -HUGE_VAL / HUGE_VAL when unbounded */
    int must_be_positive; /* strictly > 0, which FMI's inclusive min cannot say */
    /* As an FMI 3.0 variable: 1 for a scalar, the element count for the first element of an array (its value
     * reference names the array, whose elements follow in the table in row-major order), 0 for the others. */
    unsigned elements;
} fmu_variable;

/* Integration settings every FMU exposes (declared in modelDescription/shared/common.toml). */
typedef struct {
    double max_step; /* longest internal step of either solver */
    double rtol;     /* adaptive solver: relative and absolute local error bounds */
    double atol;
    int solver;      /* FMU_SOLVER_RK4 or FMU_SOLVER_DOPRI5 */
} fmu_solver_settings;

enum { FMU_SOLVER_RK4 = 1, FMU_SOLVER_DOPRI5 = 2 };

/* Lets a model function report why it failed; the layer adds the name of the function it serves. */
typedef struct fmu_diagnostics fmu_diagnostics;
void fmu_fail(fmu_diagnostics *diagnostics, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* The model's sections and derived data: completed by the model's generated header and physics file. */
struct model_parameters;
struct model_inputs;
struct model_outputs;
struct model_derived;

/* initialize (required): called when initialization ends, after the generic checks (finite, bounds);
 * validates what bounds cannot express and precomputes `derived` (for example the factorised mass
 * matrix) so that a step never repeats it. Also called, silently, when outputs are read during
 * initialization, so `derived` must be a function of the parameters alone. Returns 0 on success. */
typedef int fmu_initialize_function(const struct model_parameters *parameters, struct model_derived *derived,
                                    fmu_diagnostics *diagnostics);
/* derivatives: x_dot = f(x) under zero-order-hold inputs. Returns 0 on success. */
typedef int fmu_derivatives_function(const struct model_parameters *parameters, const struct model_derived *derived,
                                     const struct model_inputs *inputs, const double *state,
                                     double *state_derivative, fmu_diagnostics *diagnostics);
/* outputs (required): the outputs that are not states, from the state. */
typedef void fmu_outputs_function(const struct model_parameters *parameters, const struct model_derived *derived,
                                  const struct model_inputs *inputs, const double *state,
                                  struct model_outputs *outputs);
/* seed (optional): sets the states that are not FMI variables (for example a quaternion) from the
 * values of the outputs with initial="exact" (the Euler angles a user starts from). Without it, those
 * states start at 0. */
typedef void fmu_seed_function(const struct model_parameters *parameters, const struct model_derived *derived,
                               const struct model_outputs *start, double *state);
/* project (optional, with derivatives): after every integration substep, puts the state back on its
 * manifold (normalises a quaternion) or takes the decisions a continuous state cannot (switches to the
 * next waypoint). Without it, the state stays as the solver leaves it. */
typedef void fmu_project_function(const struct model_parameters *parameters, const struct model_derived *derived,
                                  const struct model_inputs *inputs, double *state);
/* advance: for a model whose state has a closed-form flow under zero-order-hold inputs (a bank of
 * harmonics, a Gauss-Markov process sampled on its own time grid), moves the state from t to t + h
 * exactly, in place of a numerical solver. `cache` is scratch of 9 n_states doubles (the solvers'
 * work space, DOPRI5_WORK_VECTORS) that keeps its contents between calls but is not part of the FMU
 * state: it starts zeroed whenever the parameters may have changed (initialization, reset, a restored
 * FMU state), and may hold only values that are a pure function of the parameters and arguments
 * (rotation factors for a step size). Returns 0 on success. */
typedef int fmu_advance_function(const struct model_parameters *parameters, const struct model_derived *derived,
                                 const struct model_inputs *inputs, double *state, double h, double *cache,
                                 fmu_diagnostics *diagnostics);
/* live_states (optional, with advance): how many leading states the parameters use (a generator that
 * holds 1000 components and runs 50); advance leaves the rest alone, so a step saves and checks only
 * these. Without it, all n_states are live. */
typedef size_t fmu_live_states_function(const struct model_parameters *parameters,
                                        const struct model_derived *derived);

/* What a model's physics file provides; the functions a model does without are NULL. */
typedef struct {
    size_t derived_size; /* sizeof(struct model_derived) */
    fmu_initialize_function *initialize;
    fmu_derivatives_function *derivatives; /* NULL when `advance` moves the state */
    fmu_outputs_function *outputs;
    fmu_seed_function *seed;
    fmu_project_function *project;
    fmu_advance_function *advance; /* NULL when a solver integrates `derivatives` */
    fmu_live_states_function *live_states;
} fmu_model_hooks;

/* Defined at the end of the model's physics file. */
extern const fmu_model_hooks model_hooks;

typedef struct {
    const char *model_identifier;
    const char *instantiation_token;
    const fmu_variable *variables; /* sorted by value reference */
    size_t n_variables;
    size_t n_states; /* the integrated vector: state variables first, then internal states */
    size_t section_size[FMU_SECTION_COUNT]; /* bytes; states: n_states * sizeof(double) */
    const fmu_model_hooks *hooks;           /* &model_hooks */
} fmu_model;

/* Generated into <Model>_variables.c from the model's TOML. */
extern const fmu_model fmu_model_definition;

#if defined(__GNUC__) && !defined(_WIN32)
#pragma GCC visibility pop
#endif

#endif
