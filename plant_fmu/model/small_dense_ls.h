/* A SUNLinearSolver for small dense systems (the FiveBar DAE's 12x12 iteration matrix):
 * LU with partial pivoting on a row-major copy of the SUNDenseMatrix. It replaces
 * SUNLinSol_Dense because that one's per-column loops cost several times more at n = 12. */
#ifndef SMALL_DENSE_LS_H
#define SMALL_DENSE_LS_H

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

/** New solver for n x n systems (n <= 16) with a SUNDenseMatrix; NULL if out of memory. */
SUNLinearSolver fb_small_dense_ls(int n, SUNContext ctx);

#endif
