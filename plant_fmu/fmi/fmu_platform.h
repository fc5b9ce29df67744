/* What differs between the platforms the FMUs are built for (Linux, Windows with MinGW or
 * MSVC): exports, printf-format checks, absolute paths. Include first: on MinGW it selects the
 * C99 printf family (%zu) before any C library header is read. */
#ifndef FMU_PLATFORM_H
#define FMU_PLATFORM_H

#if defined(__MINGW32__) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1
#endif

/* an FMI function leaves the binary (the rest is hidden: -fvisibility=hidden / no dllexport) */
#if defined(_WIN32)
#define FMU_EXPORT __declspec(dllexport)
#elif defined(__GNUC__)
#define FMU_EXPORT __attribute__((visibility("default")))
#else
#define FMU_EXPORT
#endif

/* printf-style argument checking where the compiler has it */
#if defined(__MINGW32__)
#define FMU_PRINTF_LIKE(fmt, args) __attribute__((format(__MINGW_PRINTF_FORMAT, fmt, args)))
#elif defined(__GNUC__)
#define FMU_PRINTF_LIKE(fmt, args) __attribute__((format(printf, fmt, args)))
#else
#define FMU_PRINTF_LIKE(fmt, args)
#endif

#endif
