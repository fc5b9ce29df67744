/* FiveBar plant model internals exposed for tests and benchmarks (the FMU itself only
 * exports fmi2* / fmi3*). The model registers itself as FMU_MODEL (fmu_model.h). */
#ifndef FIVEBAR_MODEL_H
#define FIVEBAR_MODEL_H

#include <stddef.h>

#include "fivebar_mechanics.h"

/** DAE residual r(y, yp) of the GGL index-2 formulation, y = (p[4], v[4], lambda[2], mu[2]),
 *  with the drive torques already saturated (tau_applied). r has 12 entries. */
void fb_plant_residual(const fb_params *par, const double tau_applied[2], const double *y,
                       const double *yp, double *r);

/** Consistent initial (y, yp) from q0, qd0 and the assembly mode (DGM, passive velocity, KKT
 *  solve for accelerations and multipliers). Returns 0, or -1 with the reason in msg. */
int fb_plant_consistent_state(const fb_params *par, const double q0[2], const double qd0[2],
                              int amode, const double tau_applied[2], double y[12], double yp[12],
                              char *msg, size_t msg_len);

/** Accelerations and multipliers consistent with y's (p, v): fills yp, y[8..9] (lambda) and
 *  zeroes mu (y[10..11]). Returns 0, or -1 if the KKT matrix is singular. */
int fb_plant_consistent_derivatives(const fb_params *par, const double tau_applied[2], double y[12],
                                    double yp[12]);

/** Iteration matrix dF/dy + cj dF/dyp of fb_plant_residual (row-major 12x12): constraint parts
 *  analytic, the mechanics part (M a + h + friction) by forward differences. */
void fb_plant_jacobian(const fb_params *par, const double *y, const double *yp, double cj,
                       double J[12][12]);

/** Project y's positions onto Phi(p) = 0 and velocities onto Phi_p v = 0 (minimum-norm
 *  corrections, one Newton step: for states already within ~1e-6 of the constraints). */
void fb_plant_project(const fb_params *par, double y[12]);

#endif
