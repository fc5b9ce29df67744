/* Five-bar multi-model computed-torque controller (C11, libc + libm only).
 *
 * Built on mechanics/include/fivebar_mechanics.h (same coordinates and
 * conventions: p = (q1, q2, phi1, phi2), absolute angles from the x axis).
 * Three parts:
 *   - models: kinematics (IGM/DGM are fb_igm/fb_dgm of the mechanics; here
 *     C-space and joint-space states, A/B, t_s, clearances), the full reduced
 *     inverse dynamic model (degenerate at kappa = 0), the simplified model
 *     (never degenerate) and the crossing criterion z^T (W_phi - Q_phi);
 *   - a trajectory object read from the CSV contract of ARCHITECTURE.md
 *     (allocation and I/O at load only);
 *   - the controller: CTC with the full, the simplified or the multi-model law
 *     plus a safety supervisor, in one step with no allocation and no I/O.
 * The controller uses its OWN identified parameters (fbc_config.model), not
 * the plant's. Every function that can fail returns a code and, where a
 * message buffer is given, writes "what = value: why" into it.
 */
#ifndef FIVEBAR_CONTROLLER_H
#define FIVEBAR_CONTROLLER_H

#include <stddef.h>

#include "fivebar_mechanics.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Version of this API; bumped on every compatible extension
 *  (2: fbc_forward_dynamics, fbc_config.ff_advance, fbc_state_*;
 *   3: stale-measurement supervision, fbc_config.stale_steps/stale_qd_min;
 *   4: stale check on the reference speed, stale_qd_ref_min, on by default;
 *   5: assembly-mode estimator fbc_mode_*, failed-crossing supervision and reaction,
 *      passive-joint sensor; fields appended to fbc_config and fbc_output;
 *   6: measured applied torque for the estimator: fbc_mode_config.applied_torque (appended
 *      to fbc_mode_config, which fbc_config embeds: rebuild against this header),
 *      fbc_set_applied_torque;
 *   7: fbc_mode_update_dgm (the DGM pair given), fbc_forward_dynamics_sensitivity;
 *   8: sequential decision of the estimator, fbc_mode_config.decision (appended);
 *   9: the hold reaction goes to a pose off the singularity, fbc_hold_target). */
#define FBC_API_VERSION 9

/** Length of the message buffers embedded in the controller. */
#define FBC_MSG_LEN 256

/* ------------------------------------------------------------------------- */
/* Models                                                                    */
/* ------------------------------------------------------------------------- */

/** Full coordinates (p, pd, pdd) of a motion given in the actuated joints.
 *  Passive angles from the DGM with assembly mode a; passive rates from the
 *  loop closure: fails with FB_ERR_SINGULAR at a Type 2 singularity. */
fb_status fbc_state_from_joints(const fb_params *par, const double q[2], const double qd[2],
                                const double qdd[2], int assembly_mode, double p[4],
                                double pd[4], double pdd[4]);

/** Full coordinates (p, pd, pdd) of a motion of C (position, velocity, acceleration),
 *  via the IGM with working modes w: regular at Type 2, fails only at Type 1
 *  (FB_ERR_SINGULAR) or outside the workspace (FB_ERR_UNREACHABLE). */
fb_status fbc_state_from_cartesian(const fb_params *par, const double C[2], const double Cd[2],
                                   const double Cdd[2], const int working_mode[2], double p[4],
                                   double pd[4], double pdd[4]);

/** First-order model A t = B qd: A = [(C-B1)^T; (C-B2)^T] (row-major),
 *  B = diag(l1 l2 sin(phi_i - q_i)) returned as its diagonal b[2]. */
void fbc_first_order(const fb_params *par, const double p[4], double A[2][2], double b[2]);

/** Unit singular direction t_s = ez x u1 (u1 the unit vector of distal link 1). */
void fbc_singular_direction(const double p[4], double ts[2]);

/** Distance to Type 1 singularities: min_i |sin(phi_i - q_i)| (0 = a leg stretched/folded). */
double fbc_type1_clearance(const double p[4]);

/** Distance |B2 - B1| (m) to the degenerate configuration B1 = B2. */
double fbc_b1b2_distance(const fb_params *par, const double q[2]);

/** Unit vector z of Phi_phi for its smallest singular value (its null vector at
 *  Type 2), sign fixed so that z[0] - z[1] >= 0 (continuous through kappa = 0). */
void fbc_null_vector(const fb_params *par, const double p[4], double z[2]);

/** Crossing criterion z^T (W_phi - Q_phi) (N.m) for a motion (p, pd, pdd),
 *  W = M pdd + h, Q_phi = 0 (passive joints frictionless); 0 = met. */
double fbc_criterion(const fb_params *par, const double p[4], const double pd[4],
                     const double pdd[4]);

/** Full reduced inverse dynamic model: tau for the motion (p, pd, pdd) on the
 *  manifold, friction included (= fb_inverse_dynamics). Degenerates like
 *  1/kappa near Type 2 unless the criterion holds; FB_ERR_SINGULAR at kappa = 0. */
fb_status fbc_tau_full(const fb_params *par, const double p[4], const double pd[4],
                       const double pdd[4], double tau[2]);

/** Simplified model, never degenerate: proximal links + rotors, the share
 *  m2 (1 - s2/l2) of each distal mass lumped at its elbow, gravity, friction;
 *  the platform side (payload, distal share at C, distal rotation) is dropped. */
void fbc_tau_simplified(const fb_params *par, const double q[2], const double qd[2],
                        const double qdd[2], double tau[2]);

/** Forward dynamics of the plant model (regular at Type 2): pdd from p, pd and motor
 *  torques, solving [M Phi_p^T; Phi_p 0] [pdd; lambda] = [Q - h; -gamma], friction in Q.
 *  lambda may be NULL; FB_ERR_SINGULAR only if the constraint Jacobian loses rank. */
fb_status fbc_forward_dynamics(const fb_params *par, const double p[4], const double pd[4],
                               const double tau[2], double pdd[4], double lambda[2]);

/** fbc_forward_dynamics (pdd, lambda: the same bits) plus the response of the actuated
 *  accelerations to the motor torques, dqdd_dtau[i][j] = d qdd_i / d tau_j: qdd is affine in
 *  tau, so this is the reduced inverse inertia (the upper-left 2x2 block of the KKT matrix's
 *  inverse; symmetric, and regular at Type 2 like the solve), from the same factorisation. */
fb_status fbc_forward_dynamics_sensitivity(const fb_params *par, const double p[4],
                                           const double pd[4], const double tau[2],
                                           double pdd[4], double lambda[2], double dqdd_dtau[2][2]);

/* ------------------------------------------------------------------------- */
/* Trajectory (CSV contract of ARCHITECTURE.md)                              */
/* ------------------------------------------------------------------------- */

/** Number of columns of a trajectory row, in the order of the header
 *  t,x,y,xd,yd,xdd,ydd,q1,q2,qd1,qd2,qdd1,qdd2,kappa. */
#define FBC_TRAJ_COLS 14

/** Opaque trajectory: samples at a fixed period, validated at load. */
typedef struct fbc_trajectory fbc_trajectory;

/** Reference at one instant, interpolated: q and x,y by cubic Hermite with their
 *  rates, qd and xd,yd by cubic Hermite with the accelerations, qdd and kappa linear.
 *  Before the first sample: first pose at rest; after the last: last pose at rest. */
typedef struct {
    double q[2], qd[2], qdd[2];
    double x, y, xd, yd, xdd, ydd;
    double kappa;
} fbc_reference;

/** Bounds checked before allocation: rows of a trajectory, bytes of its file
 *  (the Python reader, trajectory_csv, has the same). */
#define FBC_TRAJ_MAX_ROWS 1000000u
#define FBC_TRAJ_MAX_BYTES (512u * FBC_TRAJ_MAX_ROWS)
/** A file without 'rows'/'data_crc32' metadata must end at rest: every velocity and
 *  acceleration column of its last row within this of zero (SI units). */
#define FBC_TRAJ_REST_TOL 1e-6

/** Read and validate a trajectory CSV (see README): '#' metadata lines, the exact
 *  header, then rows at a fixed period; q must equal IGM(x, y) of par (working
 *  modes par->working_mode) within tol_q rad, kappa within 1e-6 + tol_q.
 *  Whole or refused: with 'rows' and 'data_crc32' metadata (the planner's), the row
 *  count and the CRC-32 (zlib's) of every byte after the header line must match, and
 *  the span must match 'duration_s' when given; without them the last row must be at
 *  rest (FBC_TRAJ_REST_TOL). Only a regular file of at most FBC_TRAJ_MAX_BYTES.
 *  Returns NULL and writes "path:line:column: reason" to msg on any error. */
fbc_trajectory *fbc_trajectory_load(const char *path, const fb_params *par, double tol_q,
                                    char *msg, size_t msg_len);

/** Same validation as fbc_trajectory_load (completeness included) for the text of a
 *  CSV held in memory; 'origin' names it in error messages. */
fbc_trajectory *fbc_trajectory_parse(const char *text, const char *origin, const fb_params *par,
                                     double tol_q, char *msg, size_t msg_len);

/** Same validation for n rows of FBC_TRAJ_COLS doubles (row-major), copied. */
fbc_trajectory *fbc_trajectory_from_rows(const double *rows, size_t n_rows, const fb_params *par,
                                         double tol_q, char *msg, size_t msg_len);

/** Free a trajectory (NULL is fine). */
void fbc_trajectory_free(fbc_trajectory *traj);

/** Number of samples. */
size_t fbc_trajectory_length(const fbc_trajectory *traj);

/** Sample period (s). */
double fbc_trajectory_period(const fbc_trajectory *traj);

/** Time of the first and of the last sample (s). */
void fbc_trajectory_span(const fbc_trajectory *traj, double *t_first, double *t_last);

/** Copy row i (FBC_TRAJ_COLS doubles) into row; -1 if i is out of range. */
int fbc_trajectory_row(const fbc_trajectory *traj, size_t i, double *row);

/** Value of a '# key = value' metadata line, or NULL when absent. */
const char *fbc_trajectory_meta(const fbc_trajectory *traj, const char *key);

/** Interpolated reference at time t (no allocation); -1 if t is not finite. */
int fbc_trajectory_eval(const fbc_trajectory *traj, double t, fbc_reference *ref);

/** Target of the hold reaction of a failed crossing at time t: the first row at or after t
 *  with |kappa| >= kappa_min, kappa keeping one sign from t to it (on along the joint path,
 *  away from kappa = 0: the joints keep tracking when a robot falls back, and |kappa| depends
 *  on q only; the controller takes kappa_min = kappa_on + mode_ref_margin and holds that q on
 *  the robot's own branch). Its q in q. Returns the row index, or -1 when there is none (q
 *  unchanged; the controller then holds the fault pose). */
long fbc_hold_target(const fbc_trajectory *traj, double t, double kappa_min, double q[2]);

/* ------------------------------------------------------------------------- */
/* Assembly-mode estimator (src/mode_estimator.c)                            */
/* ------------------------------------------------------------------------- */

/** Longest estimator window (samples), longest torque delay (samples) + 1, ring length. */
#define FBC_MODE_MAX_WINDOW 200
#define FBC_MODE_MAX_DELAY 8
#define FBC_MODE_RING (FBC_MODE_MAX_WINDOW + 2)

/** Crossing state (fbc_mode_output.state; the controller FMU's crossingState). */
typedef enum {
    FBC_CROSS_APPROACHING = 0, /* no band passage yet: still in the start mode */
    FBC_CROSS_IN_BAND = 1,     /* |kappa| < kappa_band, or left it and not yet decided */
    FBC_CROSS_CROSSED = 2,     /* decided after a band passage: the other mode than at start */
    FBC_CROSS_RETURNED = 3     /* decided after a band passage: back in the start mode */
} fbc_crossing_state;

/** Decision after a band passage (fbc_mode_config.decision). */
typedef enum {
    FBC_DECIDE_WINDOW = 0,    /* the full window's fit, confirm windows in a row */
    FBC_DECIDE_SEQUENTIAL = 1 /* the fit grows sample by sample from the band exit (a sequential
                                 test) until it is the full window, confirm fits in a row */
} fbc_mode_decision;

/** Estimator settings. Start from fbc_mode_config_default(). */
typedef struct {
    int window;         /* samples of the fit window, [4, FBC_MODE_MAX_WINDOW]; default 20 */
    double sigma_q;     /* encoder noise std (rad), >= 0; default 17-bit quantization res/sqrt(12) */
    double decide_llr;  /* |log-likelihood ratio| that decides after a band passage; default 9.2 */
    double kappa_band;  /* |kappa| below which the modes are not told apart; default 0.15 */
    int delay_steps;    /* samples between a torque command and the plant; default 1 */
    int fit_extra;      /* the window fit: 0 plain, 1 a free gain on the predicted motion (an
                           inertia error), 2 a free constant acceleration per axis (a torque
                           offset: friction, payload), 3 plain with a torque offset per axis
                           calibrated where the mode is known and frozen from the band on
                           (the same in both hypotheses); default 2 */
    int confirm;        /* windows with |LLR| >= decide_llr of one sign, none of the other sign
                           between them, that a decision needs, >= 1; default 3 */
    double certain_kappa; /* floor of the bound on |kappa| below which the mode may have changed
                           (the bound adds 3x the largest |kappa| step of the last 3 samples, so a
                           sign change between two samples is not missed); above it since the mode
                           was last known, the mode is certain; in (0, kappa_band), default 0.02 */
    int applied_torque; /* 1: the torque argument of fbc_mode_update is the measured torque that
                           acted over the interval ending at t (a drive's "torque actual value",
                           CiA 402 0x6077), used as is; 0: it is the previous command, delayed
                           by delay_steps; default 0 */
    int decision;       /* fbc_mode_decision: how a band passage is decided; default window */
} fbc_mode_config;

/** Estimate after one sample. */
typedef struct {
    int mode;           /* +1, -1, or 0 while undecided */
    double confidence;  /* posterior of mode from the most decisive window since the band
                           passage, in [0, 1]; 1 for the known start mode; 0 when undecided */
    int state;          /* fbc_crossing_state */
    double llr;         /* log-likelihood ratio of the current window, > 0 favours +1 */
    double rss[2];      /* residual sums of squares of the window fits, modes +1 and -1 (rad^2) */
    double abs_kappa;   /* |kappa| of the measured q (the same on both branches) */
    unsigned long contradictions; /* samples where the window contradicted the held mode */
    int certain;        /* 1: |kappa| has stayed above the certainty bound since the mode was last
                           known (start, or a decision): the mode cannot have changed */
    double tau_offset[2]; /* calibrated torque offset (N.m), fit_extra = 3; 0 otherwise */
} fbc_mode_output;

/** Estimator state: plain data of fixed size (embedded in the controller and its saved state). */
typedef struct {
    fbc_mode_config cfg;
    int start_mode, held, in_band, streak; /* streak: signed count of decisive windows */
    unsigned long passages, contradictions;
    double best_llr;
    int head, count;                      /* ring of the last samples */
    double t[FBC_MODE_RING], q[FBC_MODE_RING][2];
    double acc[2][FBC_MODE_RING][2];      /* predicted qdd of interval j, per hypothesis */
    double minv[2][FBC_MODE_RING][2][2];  /* d qdd / d tau of interval j (fit_extra = 3) */
    double kappa_prev, kappa_steps[3];    /* last |kappa| and its last 3 steps (certainty bound) */
    double cal_A[2][2], cal_b[2];         /* running normal equations of the offset (fit_extra 3) */
    double cmd[FBC_MODE_MAX_DELAY][2];    /* last torque commands, newest first */
    double phi_last[2][2];                /* passive angles of the newest sample, modes +1, -1 */
    fbc_mode_output out;
} fbc_mode_estimator;

/** Default settings (17-bit encoders, 20-sample window, one sample of delay). */
fbc_mode_config fbc_mode_config_default(void);

/** Validate settings; 0, or -1 and "mode.field = value: reason" in msg. */
int fbc_mode_config_check(const fbc_mode_config *cfg, char *msg, size_t msg_len);

/** Start an estimator in the known start mode mode0 (+1 or -1). */
void fbc_mode_init(fbc_mode_estimator *e, const fbc_mode_config *cfg, int mode0);

/** One sample: measured q at time t and the torque commanded at the previous sample (the
 *  estimator delays it by cfg.delay_steps to get what acted on the plant), or with
 *  cfg.applied_torque = 1 the measured torque that acted over (previous sample, t]. model: the
 *  controller's parameters. No allocation. Returns the estimate (owned by e). */
const fbc_mode_output *fbc_mode_update(fbc_mode_estimator *e, const fb_params *model, double t,
                                       const double q[2], const double tau[2]);

/** fbc_mode_update with the DGM of q already computed (the controller's step has it): dgm and
 *  its status dgm_status from fb_dgm_both(model, q, dgm). The same bits as fbc_mode_update. */
const fbc_mode_output *fbc_mode_update_dgm(fbc_mode_estimator *e, const fb_params *model,
                                           double t, const double q[2], const double tau[2],
                                           const fb_dgm_pair *dgm, fb_status dgm_status);

/** sizeof(fbc_mode_estimator), for bindings that allocate it. */
size_t fbc_mode_estimator_size(void);

/** Name of a crossing state ("approaching", "in band", "crossed", "returned"). */
const char *fbc_crossing_state_name(int state);

/* ------------------------------------------------------------------------- */
/* Controller                                                                */
/* ------------------------------------------------------------------------- */

/** Which inverse dynamic model the CTC uses. */
typedef enum {
    FBC_VARIANT_FULL = 0,        /* full reduced model everywhere */
    FBC_VARIANT_SIMPLIFIED = 1,  /* simplified model everywhere */
    FBC_VARIANT_MULTIMODEL = 2   /* full for |kappa| > kappa_on, simplified below kappa_off */
} fbc_variant;

/** Model that produced this step's torque (fbc_output.active_model). */
typedef enum {
    FBC_MODEL_NONE = -1,        /* no torque computed (fault) */
    FBC_MODEL_FULL = 0,
    FBC_MODEL_SIMPLIFIED = 1,
    FBC_MODEL_BLEND = 2         /* 0 < blend weight < 1 */
} fbc_model;

/** Latched supervisor faults (0 = none). Any fault gives zero torque until reset. */
typedef enum {
    FBC_FAULT_NONE = 0,
    FBC_FAULT_NONFINITE_MEAS = 1,   /* NaN/inf in t, q_meas or qd_meas */
    FBC_FAULT_NONFINITE_REF = 2,    /* NaN/inf in the reference */
    FBC_FAULT_POSITION_LIMIT = 3,   /* q outside [q_min, q_max] */
    FBC_FAULT_VELOCITY_LIMIT = 4,   /* |qd| > qd_max */
    FBC_FAULT_FOLLOWING_ERROR = 5,  /* |q_ref - q| > following_error_max */
    FBC_FAULT_UNREACHABLE = 6,      /* measured q has no assembly (legs cannot close) */
    FBC_FAULT_TYPE1 = 7,            /* measured pose too close to a Type 1 singularity */
    FBC_FAULT_B1B2 = 8,             /* measured elbows closer than b1b2_min */
    FBC_FAULT_MODEL = 9,            /* model singular or non-finite torque demand */
    FBC_FAULT_NOT_STARTED = 10,     /* reserved: step on a controller that failed init */
    FBC_FAULT_STALE_MEASUREMENT = 11, /* q_i bitwise frozen stale_steps steps, reference moving */
    FBC_FAULT_FAILED_CROSSING = 12  /* the robot's assembly mode (estimated or read) differs from
                                       the reference's once it left the band by a margin; the
                                       reaction (failed_crossing_reaction) may keep a torque */
} fbc_fault;

/** What the controller does on FBC_FAULT_FAILED_CROSSING. */
typedef enum {
    FBC_REACT_STOP = 0, /* zero torque, as every other fault */
    FBC_REACT_HOLD = 1  /* hold a pose in the true mode off the singularity (fbc_hold_target,
                           reached by a smooth set-point move), with that mode's model
                           (multi-model weight on its own |kappa|); any later fault stops */
} fbc_reaction;

/** Controller configuration. Start from fbc_config_default() and change fields. */
typedef struct {
    fb_params model;            /* controller's own identified robot parameters */
    fbc_variant variant;
    double kp[2], kd[2];        /* outer loop per axis, 1/s^2 and 1/s, both > 0 */
    double kappa_on, kappa_off; /* |kappa| thresholds, 0 <= kappa_off < kappa_on < 1 */
    int blend;                  /* 1: smooth blend of the models between the thresholds */
    double tau_max[2];          /* saturation per axis (N.m), > 0 */
    double q_min[2], q_max[2];  /* joint position limits (rad) */
    double qd_max[2];           /* joint velocity limits (rad/s), > 0 */
    double following_error_max; /* trip on |q_ref_i - q_i| (rad), > 0 */
    double type1_min;           /* trip when min_i |sin(phi_i - q_i)| < this, >= 0 */
    double b1b2_min;            /* trip when |B2 - B1| < this (m), >= 0 */
    double traj_tol;            /* tolerance of q vs IGM(x, y) at trajectory load (rad) */
    double ff_advance;          /* the feedforward qdd_ref is read at t + ff_advance (s, >= 0):
                                   (delay + 1/2) periods centres it on the torque's hold interval */
    int stale_steps;            /* trip when some q_i repeats bit for bit this many steps in a row
                                   while |qd_ref_i| > stale_qd_ref_min (a frozen sensor); 0 = off;
                                   default 20 */
    double stale_qd_ref_min;    /* rad/s, >= 0; default 0.05 */
    /* assembly mode (API 5) */
    int mode_estimator;         /* 1: estimate the mode (fbc_mode_*), use its branch for the
                                   measured pose (simplified model only while undecided) and
                                   supervise it; 0: the DGM branch closest to the reference; default 0 */
    fbc_mode_config mode;       /* estimator settings */
    double mode_ref_margin;     /* failed crossing: the reference's |kappa| > mode.kappa_band + this
                                   and its mode differs from the robot's; >= 0, default 0.05 */
    int failed_crossing_reaction; /* fbc_reaction; default FBC_REACT_STOP */
    int passive_sensor;         /* 1: phi1 is measured (fbc_set_passive_angle before every step):
                                   the mode is read from it and the estimate cross-checked; default 0 */
    double mode_certain_margin; /* failed crossing when the mode is certain (read, or the estimate's
                                   |kappa| never near 0 since known) and the measured |kappa| >
                                   mode.certain_kappa: the reference past kappa = 0 by this; >= 0,
                                   default 0.05 */
    double mode_certain_horizon; /* ... unless the measured |kappa| would reach 0 within this at
                                   its rate over the last 5 samples (a late crossing); s, >= 0,
                                   default 0.05 */
} fbc_config;

/** Output of one control step. */
typedef struct {
    double tau[2];              /* applied torque, after saturation (0 on fault) */
    double tau_demand[2];       /* torque the law demanded, before saturation */
    double q_ref[2], qd_ref[2], qdd_ref[2]; /* qdd_ref: the feedforward used (t + ff_advance) */
    double x_ref, y_ref, kappa_ref;
    double x, y, kappa;         /* measured, from the DGM (branch closest to the reference);
                                   NaN when a fault stopped the step before the DGM */
    double error[2];            /* q_ref - q_meas */
    int active_model;           /* fbc_model */
    double blend_weight;        /* 1 = full model, 0 = simplified */
    int saturated[2];           /* 1 when tau was clipped this step */
    unsigned long saturation_count[2]; /* steps clipped since init/reset */
    unsigned long steps;        /* steps since init/reset */
    int fault;                  /* fbc_fault, latched */
    const char *fault_message;  /* "" when fault == 0; owned by the controller */
    int mode_est;               /* robot's assembly mode as the controller takes it: the
                                   sensor's, else the estimate (+1/-1, 0 undecided), else (estimator
                                   off) the sign of the branch closest to the reference */
    double mode_conf;           /* confidence in mode_est, [0, 1] (1 read from the sensor, 0 with
                                   the estimator off or undecided) */
    int crossing_state;         /* fbc_crossing_state of the estimator (APPROACHING when off) */
    int mode_sensor;            /* mode read from the passive-joint sensor, 0 without one */
    unsigned long mode_disagreements; /* steps where estimate and sensor (both decided) differed */
    int holding;                /* 1 while the hold reaction of a failed crossing drives the robot */
    double mode_llr;            /* the estimator's log-likelihood ratio this step (> 0 favours +1) */
} fbc_output;

/** Opaque controller state. */
typedef struct fbc_controller fbc_controller;

/** Configuration with the project parameters (fb_params_default()) as the model,
 *  the multi-model variant and gains for wn = 60 rad/s, zeta = 1. */
fbc_config fbc_config_default(void);

/** Kp = wn^2, Kd = 2 zeta wn on both axes of cfg; -1 and a message if wn or zeta <= 0. */
int fbc_config_set_gains(fbc_config *cfg, double wn, double zeta, char *msg, size_t msg_len);

/** Validate a configuration; 0, or -1 and "field = value: reason" in msg. */
int fbc_config_check(const fbc_config *cfg, char *msg, size_t msg_len);

/** Create a controller for cfg following traj (borrowed: it must outlive the controller).
 *  Validates cfg and checks the whole reference against the supervisor limits.
 *  Returns NULL and writes the reason to msg on error. */
fbc_controller *fbc_create(const fbc_config *cfg, const fbc_trajectory *traj, char *msg,
                           size_t msg_len);

/** Free a controller (NULL is fine). */
void fbc_destroy(fbc_controller *ctrl);

/** Clear the latched fault, counters and switching state. */
void fbc_reset(fbc_controller *ctrl);

/** One control step at time t (trajectory time) with the measured q and qd:
 *  reference, supervisor, model selection, CTC, saturation. No allocation, no I/O.
 *  Returns out->fault (0 = none); tau is always finite and zero on a fault. */
int fbc_step(fbc_controller *ctrl, double t, const double q_meas[2], const double qd_meas[2],
             fbc_output *out);

/** Latched fault code (0 = none). */
int fbc_fault_code(const fbc_controller *ctrl);

/** Latched fault message ("" when none). */
const char *fbc_fault_message(const fbc_controller *ctrl);

/** Measured absolute angle of distal link 1 (rad) for the next fbc_step (passive_sensor = 1). */
void fbc_set_passive_angle(fbc_controller *ctrl, double phi1);

/** Measured torque (N.m) that acted on the plant over the interval ending at the next fbc_step's
 *  t (the drives' "torque actual value", CiA 402 0x6077, read with q), for the estimator when
 *  mode.applied_torque = 1: it replaces the delayed command history (a drive at its limit or
 *  losing torque applies less than was commanded). Needed before every step then. */
void fbc_set_applied_torque(fbc_controller *ctrl, const double tau[2]);

/** The assembly mode a passive-joint reading phi1 (rad) means at joints q: the DGM branch whose
 *  phi1 is closer (+1 on a tie); 0 when the DGM has no solution. *abs_kappa (may be NULL): |kappa|
 *  of the +1 branch there. What fbc_step reads with passive_sensor = 1. */
int fbc_passive_mode(const fb_params *par, const double q[2], double phi1, double *abs_kappa);

/** The assembly-mode estimator of the controller (its state after the last step). */
const fbc_mode_estimator *fbc_get_mode_estimator(const fbc_controller *ctrl);

/** Short name of a fault code ("none", "position limit", ...). */
const char *fbc_fault_name(int code);

/** The configuration the controller runs with. */
const fbc_config *fbc_get_config(const fbc_controller *ctrl);

/** Size in bytes of a saved controller state (fault, counters, switching state). */
size_t fbc_state_size(void);

/** Copy the controller's state into buf (fbc_state_size() bytes). */
void fbc_state_save(const fbc_controller *ctrl, void *buf);

/** Restore a saved state (configuration included; the trajectory stays ctrl's own);
 *  -1 and nothing changed if buf does not hold a valid configuration. */
int fbc_state_restore(fbc_controller *ctrl, const void *buf);

#ifdef __cplusplus
}
#endif
#endif
