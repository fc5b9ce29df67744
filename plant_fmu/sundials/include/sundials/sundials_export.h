/* SUNDIALS 6.4.1 export macros, written by hand (what CMake's GenerateExportHeader would write
 * for a static build): SUNDIALS is linked statically into each FMU and exports nothing. */
#ifndef SUNDIALS_EXPORT_H
#define SUNDIALS_EXPORT_H

#define SUNDIALS_EXPORT
#define SUNDIALS_NO_EXPORT
#define SUNDIALS_DEPRECATED
#define SUNDIALS_DEPRECATED_EXPORT
#define SUNDIALS_DEPRECATED_NO_EXPORT

#endif /* SUNDIALS_EXPORT_H */
