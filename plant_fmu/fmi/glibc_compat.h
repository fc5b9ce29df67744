/* Linux binaries that load on glibc 2.17 and later (the manylinux2014 baseline).
 * glibc 2.27-2.35 gave some libm functions new symbol versions (faster, same results to the
 * last bit or within 1 ulp by their contract); a reference would then require the newer glibc.
 * Force-included (-include) into every C file of the build: each .symver binds the reference
 * to the version every glibc since 2.17 has. The test_glibc_baseline test reads objdump -T. */
#ifndef FIVEBAR_GLIBC_COMPAT_H
#define FIVEBAR_GLIBC_COMPAT_H
#if defined(__linux__) && !defined(__ANDROID__)
#if defined(__x86_64__)
#define FIVEBAR_GLIBC_BASE "GLIBC_2.2.5"
#elif defined(__aarch64__)
#define FIVEBAR_GLIBC_BASE "GLIBC_2.17"
#endif
#ifdef FIVEBAR_GLIBC_BASE
#define FIVEBAR_PIN(f) __asm__(".symver " #f "," #f "@" FIVEBAR_GLIBC_BASE);
FIVEBAR_PIN(exp) FIVEBAR_PIN(exp2) FIVEBAR_PIN(log) FIVEBAR_PIN(log2) FIVEBAR_PIN(pow)
FIVEBAR_PIN(expf) FIVEBAR_PIN(exp2f) FIVEBAR_PIN(logf) FIVEBAR_PIN(log2f) FIVEBAR_PIN(powf)
FIVEBAR_PIN(hypot) FIVEBAR_PIN(hypotf)
#undef FIVEBAR_PIN
/* fstat became a libc symbol in glibc 2.33; older <sys/stat.h> turned it into a call of
 * __fxstat(_STAT_VER, ...), which every glibc still exports: FIVEBAR_FSTAT makes that call */
struct stat;
extern int __fxstat(int ver, int fd, struct stat *st);
__asm__(".symver __fxstat,__fxstat@" FIVEBAR_GLIBC_BASE);
#if defined(__x86_64__)
#define FIVEBAR_FSTAT(fd, st) __fxstat(1, (fd), (st)) /* _STAT_VER_LINUX */
#else
#define FIVEBAR_FSTAT(fd, st) __fxstat(0, (fd), (st)) /* generic: _STAT_VER_KERNEL */
#endif
#endif
#endif
#endif
