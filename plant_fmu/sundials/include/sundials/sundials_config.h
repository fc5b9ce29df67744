/* SUNDIALS 6.4.1 configuration, written by hand for the FMUs' static SUNDIALS build
 * (what SUNDIALS' CMake would generate from include/sundials/sundials_config.in with:
 * double precision, 64-bit index, no MPI, no profiling/monitoring, logging off, and only
 * ARKODE, IDA, the serial N_Vector, the dense matrix / linear solver and the Newton solver).
 * Portable C99: no compiler-specific test results, so it serves every target. */
#ifndef _SUNDIALS_CONFIG_H
#define _SUNDIALS_CONFIG_H

#include "sundials/sundials_export.h"

#ifndef SUNDIALS_DEPRECATED_MSG
#  if defined(__GNUC__) || defined(__clang__)
#    define SUNDIALS_DEPRECATED_MSG(msg) __attribute__((__deprecated__(msg)))
#  elif defined(_MSC_VER)
#    define SUNDIALS_DEPRECATED_MSG(msg) __declspec(deprecated(msg))
#  else
#    define SUNDIALS_DEPRECATED_MSG(msg)
#  endif
#endif
#ifndef SUNDIALS_DEPRECATED_EXPORT_MSG
#  define SUNDIALS_DEPRECATED_EXPORT_MSG(msg) SUNDIALS_EXPORT SUNDIALS_DEPRECATED_MSG(msg)
#endif
#ifndef SUNDIALS_DEPRECATED_NO_EXPORT_MSG
#  define SUNDIALS_DEPRECATED_NO_EXPORT_MSG(msg) SUNDIALS_NO_EXPORT SUNDIALS_DEPRECATED_MSG(msg)
#endif

#define SUNDIALS_VERSION "6.4.1"
#define SUNDIALS_VERSION_MAJOR 6
#define SUNDIALS_VERSION_MINOR 4
#define SUNDIALS_VERSION_PATCH 1
#define SUNDIALS_VERSION_LABEL ""
#define SUNDIALS_GIT_VERSION ""

/* C99 provides fabsl/expl..., isinf/isnan, inline, snprintf and va_copy */
#define SUNDIALS_C_COMPILER_HAS_MATH_PRECISIONS
#define SUNDIALS_C_COMPILER_HAS_ISINF_ISNAN
#define SUNDIALS_C_COMPILER_HAS_INLINE
#define SUNDIALS_C_COMPILER_HAS_SNPRINTF_AND_VA_COPY

#define SUNDIALS_DOUBLE_PRECISION 1
#define SUNDIALS_INT64_T 1
#define SUNDIALS_INDEX_TYPE int64_t

#define SUNDIALS_LOGGING_LEVEL 0
#define SUNDIALS_MPI_ENABLED 0

#define SUNDIALS_ARKODE 1
#define SUNDIALS_IDA 1
#define SUNDIALS_NVECTOR_SERIAL 1
#define SUNDIALS_SUNMATRIX_DENSE 1
#define SUNDIALS_SUNLINSOL_DENSE 1
#define SUNDIALS_SUNNONLINSOL_NEWTON 1

#ifndef SUNDIALS_CXX_INLINE
#define SUNDIALS_CXX_INLINE inline
#endif
#ifndef SUNDIALS_C_INLINE
#define SUNDIALS_C_INLINE inline
#endif
#ifdef __cplusplus
#define SUNDIALS_INLINE SUNDIALS_CXX_INLINE
#else
#define SUNDIALS_INLINE SUNDIALS_C_INLINE
#endif
#define SUNDIALS_STATIC_INLINE static SUNDIALS_INLINE

#endif /* _SUNDIALS_CONFIG_H */
