/* FiveBar plant internals shared by its parts (not a public interface):
 *   fivebar_equations.c  the equations, plain functions over arrays
 *   fivebar_ida.c        SUNDIALS IDA on the index-2 DAE (solver.method = 1)
 *   fivebar_erk.c        SUNDIALS ARKODE ERKStep on the index-1 ODE (solver.method = 3 RK4,
 *                        default; 2 Dormand-Prince)
 *   fivebar_model.c      variables, parameters, life cycle, FMU state (FMU_MODEL) */
#ifndef FIVEBAR_PLANT_H
#define FIVEBAR_PLANT_H

#include <math.h>
#include <stdint.h>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include "fivebar_equations.h"
#include "fmu_model.h"

#define NY 12
#define FB_METHOD_IDA 1
#define FB_METHOD_DOPRI5 2
#define FB_METHOD_RK4 3

/* Everything that a saved FMU state must hold (plain data, copied as bytes). */
typedef struct {
    uint64_t magic;
    fb_params par;
    double q0[2], qd0[2];
    int32_t amode0, cpr;
    double rtol, atol, max_step;
    double tau[2];      /* commanded torques (inputs) */
    double fext[2];     /* external force on C (inputs), N */
    double tau_acted[2]; /* saturated torques held over the last communication step (0 before
                          * the first): tauActed, state, independent of the current tau */
    double t;
    double y[NY], yp[NY];
    fb_trig trig;       /* sin, cos of y's angles: the reported state's, for the outputs */
    fb_loads loads_step;    /* ERKStep: the loads of the step that reached y */
    int32_t derivs_pending; /* ERKStep: yp and lambda (y[8..9]) not yet computed for y */
    int32_t initialized; /* 1 after exit_init: y, yp are the integrator's state */
    int32_t consistent;  /* 1 when y, yp hold the consistent initial state of the current parameters */
    int64_t steps_before, res_before, jac_before; /* IDA counts before the last (re)start */
    fb_loads loads_hist;  /* applied loads of IDA's current history */
    double res_solver;    /* |Phi| of the integrator's solution at t before the projection, m */
    int32_t method;       /* FB_METHOD_RK4, FB_METHOD_DOPRI5 or FB_METHOD_IDA */
    double rk_h;          /* DOPRI5: ERKStep's next step size at the last communication point, s
                           * (0 = none yet: ERKStep estimates it) */
    int64_t rk_steps, rk_evals; /* ERKStep: accepted steps, right-hand side evaluations */
} fb_data;

typedef struct {
    fb_data d;
    fmu_env *env;
    SUNContext ctx;
    void *ida;
    N_Vector yv, ypv, idv;
    SUNMatrix A;
    SUNLinearSolver LS;
    void *erk;   /* ARKODE ERKStep (solver.method 2, 3), created on first use */
    int32_t erk_method; /* the method erk was set up for */
    N_Vector xv; /* its state (p, v) */
    fb_loads erk_loads; /* the loads held over ERKStep's current communication step */
    double rk4_key[3], rk4_hmax; /* RK4's largest step for (rtol, maxStep, damping rate) = key */
    fb_trig end_trig;   /* trig of the state an integrator just reached (if end_trig_valid) */
    int end_trig_valid;
} fb_model;

/** The loads the plant sees: torques saturated at drive.tauMax, the external force. */
fb_loads fb_applied_loads(const fb_data *d);

/** Error-weight tolerance of state component i (0..7) with value yi: angles absolute
 *  (rtol x 1 rad + atol, they are periodic), velocities relative + absolute. Inline: ERKStep
 *  computes the weights at every reset, i.e. every communication step. */
static inline double fb_tolerance(const fb_data *d, int i, double yi)
{
    return i < 4 ? d->rtol + d->atol : d->rtol * fabs(yi) + d->atol;
}

/** 1 if a SUNDIALS flag is a success, else logs "what failed with flag" and returns 0. */
int fb_sun_ok(fb_model *m, int flag, const char *what);

/** SUNDIALS error handler: forwards to the FMU logger. */
void fb_sun_err(int code, const char *module, const char *function, char *msg, void *user);

/** IDA: (re)start at d.t from d.y, d.yp. Returns 1, or 0 after logging. */
int fb_ida_start(fb_model *m);

/** IDA: advance d.y, d.yp from t to tout (restart if the loads changed). 0 or -1 (logged). */
int fb_ida_advance(fb_model *m, double t, double tout);

/** IDA's counters of the current run: steps, residual evaluations, Jacobian evaluations. */
void fb_ida_counts(const fb_model *m, int64_t c[3]);

/** ERKStep (RK4 or Dormand-Prince, d.method): advance d.y's (p, v) from t to tout with the
 *  loads held. 0 or -1 (logged). */
int fb_erk_advance(fb_model *m, double t, double tout);

/** Frees both integrators' memory (they are recreated on next use). */
void fb_solvers_free(fb_model *m);

#endif
