/* Five-bar mechanics shared by the plant FMU and the controller library.
 *
 * Full coordinates p = (q1, q2, phi1, phi2): actuated angles qi at Ai and
 * absolute angles phi_i of the distal links, all from the x axis.
 * Equations of motion (METHOD.md section 3):
 *     M(p) pdd + h(p, pd) + Phi_p(p)^T lambda = Q,     Phi(p) = 0
 * with Q = (tau1 - f(qd1), tau2 - f(qd2), 0, 0). The payload at C is split
 * half on each leg's distal link end (equivalent on the constraint manifold).
 * C11, libc + libm only, no allocation, no I/O, no globals.
 */
#ifndef FIVEBAR_MECHANICS_H
#define FIVEBAR_MECHANICS_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Robot parameters in SI units (meanings in fivebar_params/fivebar.toml). */
typedef struct {
    double d, l1, l2;
    double I1, m1, s1, m2, s2, I2, mp;
    double fv, fc, v_smooth;
    double tau_max;
    double g, tilt;
    int working_mode[2];
} fb_params;

/** Status codes of the mechanics functions (0 = success). */
typedef enum {
    FB_OK = 0,
    FB_ERR_NONFINITE = 1,    /* an input is NaN or infinite */
    FB_ERR_UNREACHABLE = 2,  /* the pose does not exist (legs cannot close) */
    FB_ERR_DEGENERATE = 3,   /* B1 = B2: C is undetermined */
    FB_ERR_BAD_MODE = 4,     /* a mode that is not +1 / -1 */
    FB_ERR_SINGULAR = 5      /* a matrix to invert is singular (Type 2) */
} fb_status;

/** The reference parameter set (generated from fivebar_params/fivebar.toml). */
fb_params fb_params_default(void);

/** Check a parameter set; returns 0, or -1 and writes "name = value: reason" to msg. */
int fb_params_check(const fb_params *par, char *msg, size_t msg_len);

/** Human-readable text of a status code. */
const char *fb_status_text(fb_status s);

/** Base joint Ai (i = 0 or 1) position. */
void fb_base(const fb_params *par, int i, double A[2]);

/** Elbow positions B1, B2 for actuated angles q. */
void fb_elbows(const fb_params *par, const double q[2], double B1[2], double B2[2]);

/** Relative excess of |B1B2| over 2 l2 that fb_dgm still takes as the stretched Type 2 pose
 *  (1e-4: ten times the elbow error of a 17-bit encoder on the reference robot). */
#define FB_DGM_STRETCH_TOL 1e-4

/** Direct geometric model: C and phi from q and an assembly mode a = +-1.
 *  |B1B2| up to 2 l2 (1 + FB_DGM_STRETCH_TOL) gives the stretched pose (h = 0). */
fb_status fb_dgm(const fb_params *par, const double q[2], int assembly_mode,
                 double C[2], double phi[2]);

/** Both assembly modes of the DGM from one elbow computation (fb_dgm's arithmetic: the same
 *  bits). C[0] is the pose of mode +1, C[1] of mode -1; s = |B1B2| (fbc_b1b2_distance). */
typedef struct {
    double B1[2], B2[2], s, C[2][2];
} fb_dgm_pair;

/** Fill d for actuated angles q; the status of fb_dgm (the same for both modes). */
fb_status fb_dgm_both(const fb_params *par, const double q[2], fb_dgm_pair *d);

/** The passive angles phi of mode a = +-1 of a pair from fb_dgm_both (a not checked). */
void fb_dgm_angles(const fb_dgm_pair *d, int assembly_mode, double phi[2]);

/** Inverse geometric model: q and phi from C with working modes w = +-1. */
fb_status fb_igm(const fb_params *par, const double C[2], const int working_mode[2],
                 double q[2], double phi[2]);

/** Signed Type 2 measure kappa = sin(phi2 - phi1); its sign is the assembly mode. */
double fb_kappa(const double phi[2]);

/** Type 1 measures sin(phi_i - q_i) of both legs (0 = leg stretched or folded). */
void fb_type1_measure(const double p[4], double s[2]);

/** End-effector C computed along leg 1 from full coordinates. */
void fb_end_effector(const fb_params *par, const double p[4], double C[2]);

/** Loop-closure residual Phi(p) = C(leg 1) - C(leg 2), metres. */
void fb_constraint(const fb_params *par, const double p[4], double Phi[2]);

/** Constraint Jacobian Phi_p (2x4, row-major); columns q1, q2, phi1, phi2. */
void fb_constraint_jacobian(const fb_params *par, const double p[4], double J[2][4]);

/** Velocity-product term gamma = (d/dt Phi_p) pd, so that Phi_p pdd + gamma = 0. */
void fb_constraint_gamma(const fb_params *par, const double p[4], const double pd[4],
                         double gamma[2]);

/** Mass matrix M(p) (4x4, symmetric positive definite). */
void fb_mass_matrix(const fb_params *par, const double p[4], double M[4][4]);

/** Bias forces h(p, pd): centrifugal terms plus gravity (dV/dp). */
void fb_bias(const fb_params *par, const double p[4], const double pd[4], double h[4]);

/** Friction torque at an actuated joint (opposes motion): fv qd + fc tanh(qd / v_smooth). */
double fb_friction(const fb_params *par, double qd);

/** Kinetic energy (J). */
double fb_kinetic_energy(const fb_params *par, const double p[4], const double pd[4]);

/** Potential energy in the (tilted) gravity field (J). */
double fb_potential_energy(const fb_params *par, const double p[4]);

/** Passive velocities from actuated ones: phid = -Phi_phi^-1 Phi_q qd (fails at Type 2). */
fb_status fb_passive_velocity(const fb_params *par, const double p[4], const double qd[2],
                              double phid[2]);

/** Passive accelerations from actuated ones: Phi_phi phidd = -(Phi_q qdd + gamma). */
fb_status fb_passive_acceleration(const fb_params *par, const double p[4], const double pd[4],
                                  const double qdd[2], double phidd[2]);

/** Full-coordinate inverse dynamics reduced to the actuated joints.
 *  Given p, pd, pdd on the constraint manifold: W = M pdd + h,
 *  lambda = -Phi_phi^-T W_phi, tau = W_q + Phi_q^T lambda + friction.
 *  lambda may be NULL. Fails (FB_ERR_SINGULAR) when |det Phi_phi| < 1e-300. */
fb_status fb_inverse_dynamics(const fb_params *par, const double p[4], const double pd[4],
                              const double pdd[4], double tau[2], double lambda[2]);

/** The full model from the actuated joints alone: fb_passive_velocity, fb_passive_acceleration
 *  and fb_inverse_dynamics in one, sharing one constraint Jacobian (the same bits as the three
 *  calls). pd, pdd: the full rates and accelerations; their status (FB_ERR_SINGULAR at Type 2). */
fb_status fb_inverse_dynamics_joints(const fb_params *par, const double p[4], const double qd[2],
                                     const double qdd[2], double pd[4], double pdd[4],
                                     double tau[2]);

#ifdef __cplusplus
}
#endif
#endif
