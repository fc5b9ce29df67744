/* Small dense direct linear solver for IDA (see small_dense_ls.h). */
#include "small_dense_ls.h"

#include <math.h>
#include <stdlib.h>

#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

#define NMAX 16

typedef struct {
    int n;
    double lu[NMAX * NMAX]; /* row-major L (unit diagonal, below) and U */
    int piv[NMAX];
    sunindextype last_flag;
} small_ls;

static SUNLinearSolver_Type ls_type(SUNLinearSolver S) { (void)S; return SUNLINEARSOLVER_DIRECT; }
static SUNLinearSolver_ID ls_id(SUNLinearSolver S) { (void)S; return SUNLINEARSOLVER_CUSTOM; }
static int ls_init(SUNLinearSolver S) { ((small_ls *)S->content)->last_flag = 0; return SUNLS_SUCCESS; }

static int ls_setup(SUNLinearSolver S, SUNMatrix A)
{
    small_ls *c = S->content;
    const int n = c->n;
    double *a = c->lu;
    const sunrealtype *d = SUNDenseMatrix_Data(A); /* column-major */
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) a[i * n + j] = d[j * n + i];
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++)
            if (fabs(a[i * n + k]) > fabs(a[p * n + k])) p = i;
        c->piv[k] = p;
        if (a[p * n + k] == 0.0) {
            c->last_flag = k + 1;
            return SUNLS_LUFACT_FAIL; /* recoverable: IDA retries with a smaller step */
        }
        if (p != k)
            for (int j = 0; j < n; j++) { double t = a[k * n + j]; a[k * n + j] = a[p * n + j]; a[p * n + j] = t; }
        const double inv = 1.0 / a[k * n + k];
        for (int i = k + 1; i < n; i++) {
            double f = (a[i * n + k] *= inv);
            if (f != 0.0)
                for (int j = k + 1; j < n; j++) a[i * n + j] -= f * a[k * n + j];
        }
    }
    c->last_flag = 0;
    return SUNLS_SUCCESS;
}

static int ls_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol)
{
    (void)A; (void)tol;
    const small_ls *c = S->content;
    const int n = c->n;
    const double *a = c->lu;
    double *xv = N_VGetArrayPointer(x);
    const double *bv = N_VGetArrayPointer(b);
    if (xv != bv)
        for (int i = 0; i < n; i++) xv[i] = bv[i];
    for (int k = 0; k < n; k++) {
        int p = c->piv[k];
        if (p != k) { double t = xv[k]; xv[k] = xv[p]; xv[p] = t; }
    }
    for (int i = 1; i < n; i++) {
        double s = xv[i];
        for (int j = 0; j < i; j++) s -= a[i * n + j] * xv[j];
        xv[i] = s;
    }
    for (int i = n - 1; i >= 0; i--) {
        double s = xv[i];
        for (int j = i + 1; j < n; j++) s -= a[i * n + j] * xv[j];
        xv[i] = s / a[i * n + i];
    }
    return SUNLS_SUCCESS;
}

static sunindextype ls_last_flag(SUNLinearSolver S) { return ((small_ls *)S->content)->last_flag; }

static int ls_space(SUNLinearSolver S, long *lrw, long *liw)
{
    (void)S;
    *lrw = NMAX * NMAX;
    *liw = NMAX;
    return SUNLS_SUCCESS;
}

static int ls_free(SUNLinearSolver S)
{
    if (!S) return SUNLS_SUCCESS;
    free(S->content);
    S->content = NULL;
    SUNLinSolFreeEmpty(S);
    return SUNLS_SUCCESS;
}

SUNLinearSolver fb_small_dense_ls(int n, SUNContext ctx)
{
    if (n < 1 || n > NMAX) return NULL;
    SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
    if (!S) return NULL;
    small_ls *c = calloc(1, sizeof *c);
    if (!c) {
        SUNLinSolFreeEmpty(S);
        return NULL;
    }
    c->n = n;
    S->content = c;
    S->ops->gettype = ls_type;
    S->ops->getid = ls_id;
    S->ops->initialize = ls_init;
    S->ops->setup = ls_setup;
    S->ops->solve = ls_solve;
    S->ops->lastflag = ls_last_flag;
    S->ops->space = ls_space;
    S->ops->free = ls_free;
    return S;
}
