/* FiveBar plant equations: plain functions over arrays, no solver, no FMI.
 *
 * State y = (p[4], v[4], lambda[2], mu[2]), p = (q1, q2, phi1, phi2) (fivebar_mechanics.h).
 * Equations of motion M(p) a + h(p, v) + Phi_p^T lambda = Q, Phi(p) = 0, with
 * Q = (tau1 - f(v1), tau2 - f(v2), 0, 0) + J_C(p)^T fext: the external force fext acts at
 * the end-effector C, expressed through leg 1, C = A1 + l1 u(q1) + l2 u(phi1). */
#ifndef FIVEBAR_EQUATIONS_H
#define FIVEBAR_EQUATIONS_H

#include <stddef.h>

#include "fivebar_mechanics.h"

/** What drives the plant over a step: saturated drive torques (N.m) and the external force
 *  on C in the base frame (N). */
typedef struct {
    double tau[2];
    double fext[2];
} fb_loads;

/** sin and cos of the four angles of p: computed once per pose and shared by M, h, Phi_p. */
typedef struct {
    double s[4], c[4];
} fb_trig;

/** Fills t with sin and cos of p's angles. */
void fb_eq_trig(const double p[4], fb_trig *t);

/** Trig of p from the trig of a nearby pose p0 by the addition formulas, sin and cos of the
 *  differences by their Taylor series (|p - p0| <= 0.05 rad: remainder < 1e-21; farther angles
 *  by libm). Equal to fb_eq_trig within an ulp or two, at a tenth of its cost: the stages of an
 *  integrator step are within h |v| of the step's start. */
void fb_eq_trig_near(const double p[4], const double p0[4], const fb_trig *t0, fb_trig *t);

/** Loop-closure residual Phi (2, m) from the trig of p (as fb_constraint). */
void fb_eq_constraint(const fb_params *par, const fb_trig *t, double Phi[2]);

/** Velocity-constraint residual Phi_p v (2, m/s) from the trig of p. */
void fb_eq_velocity_residual(const fb_params *par, const fb_trig *t, const double v[4], double r[2]);

/** Kinetic and potential energy (J) from the trig of p (as fb_kinetic_energy,
 *  fb_potential_energy). */
void fb_eq_energy(const fb_params *par, const fb_trig *t, const double v[4], double *T, double *V);

/** Accelerations a (4) and multipliers lambda (2) of the index-1 form, in closed form: M is
 *  block diagonal per leg (two 2x2 blocks), lambda from the 2x2 Schur complement
 *  Phi_p M^-1 Phi_p^T (regular at Type 2 singularities). t holds the trig of p.
 *  Returns 0, or -1 if a block or the Schur complement is singular. lambda may be NULL. */
int fb_eq_accel(const fb_params *par, const fb_loads *ld, const fb_trig *t, const double v[4],
                double a[4], double lambda[2]);

/** DAE residual r(y, yp) (12 entries) of the GGL index-2 formulation:
 *  p' - v - Phi_p^T mu, M v' + h + Phi_p^T lambda - Q, Phi, Phi_p v. */
void fb_plant_residual(const fb_params *par, const fb_loads *ld, const double *y, const double *yp,
                       double *r);

/** Iteration matrix dF/dy + cj dF/dyp of fb_plant_residual (row-major 12x12): constraint parts
 *  analytic, the dynamic part (M a + h + friction - Q) by forward differences. */
void fb_plant_jacobian(const fb_params *par, const fb_loads *ld, const double *y, const double *yp,
                       double cj, double J[12][12]);

/** Accelerations and multipliers consistent with y's (p, v): fills yp, y[8..9] (lambda) and
 *  zeroes mu (y[10..11]). Returns 0, or -1 if the KKT matrix is singular. */
int fb_plant_consistent_derivatives(const fb_params *par, const fb_loads *ld, double y[12],
                                    double yp[12]);

/** Consistent initial (y, yp) from q0, qd0 and the assembly mode (DGM, passive velocity,
 *  accelerations and multipliers). Returns 0, or -1 with the reason in msg. */
int fb_plant_consistent_state(const fb_params *par, const double q0[2], const double qd0[2],
                              int amode, const fb_loads *ld, double y[12], double yp[12],
                              char *msg, size_t msg_len);

/** Projects y's positions onto Phi(p) = 0 and velocities onto Phi_p v = 0 (minimum-norm
 *  corrections, one Newton step: for states already within ~1e-6 of the constraints).
 *  t_in: the trig of y's angles if known (else NULL); t (may be NULL) receives the trig of the
 *  new p. Returns |Phi| before the projection (m). */
double fb_plant_project(const fb_params *par, double y[12], const fb_trig *t_in, fb_trig *t);

#endif
