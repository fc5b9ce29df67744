/* Tiny test harness shared by the controller's C tests. */
#ifndef CONTROLLER_TEST_UTIL_H
#define CONTROLLER_TEST_UTIL_H
#include <stdio.h>

#include "fivebar_controller.h"

extern int tu_failures, tu_checks;
#define CHECK(cond, ...) do { tu_checks++; if (!(cond)) { tu_failures++; \
    fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__); fprintf(stderr, __VA_ARGS__); \
    fprintf(stderr, "\n"); } } while (0)

/** Uniform random number in [lo, hi] (deterministic rand()). */
double tu_urand(double lo, double hi);

/** CHECK that fbc_config_check refuses c with a message containing needle. */
void tu_expect_bad_config(const fbc_config *c, const char *needle);

/** Print the summary; returns the process exit status. */
int tu_report(const char *name);

/** Random reachable C with |kappa| > kmin and Type 1 clearance > smin (working modes of par). */
void tu_random_pose(const fb_params *par, double kmin, double smin, double C[2]);

/** C on the Type 2 locus on the segment x = x0, y in [y_lo, y_hi] (bisection on kappa). */
int tu_singular_point(const fb_params *par, double x0, double y_lo, double y_hi, double C[2]);

/** Rows of a smooth rest-to-rest C-space trajectory from Ca to Cb (degree-5 polynomial,
 *  duration T, period dt, at most max_rows); returns the number of rows. */
size_t tu_make_rows(const fb_params *par, const double Ca[2], const double Cb[2], double T,
                    double dt, double *rows, size_t max_rows);
#endif
