/* Trajectory CSV contract: reading, validation, interpolation (fivebar_controller.h). */
#define _POSIX_C_SOURCE 200809L /* fstat, fileno */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#ifndef M_PI
#define M_PI 3.14159265358979323846 /* not in strict C11 */
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#ifndef FIVEBAR_FSTAT /* plant_fmu/fmi/glibc_compat.h pins it on Linux builds for old glibc */
#define FIVEBAR_FSTAT(fd, st) fstat((fd), (st))
#endif

#include "fivebar_controller.h"

#ifdef _WIN32
#include <windows.h>
/* paths are UTF-8 (FMI strings): Windows' fopen reads the ANSI code page, _wfopen UTF-16 */
static FILE *fopen_utf8(const char *path, const char *mode)
{
    wchar_t wpath[4096], wmode[8];
    if (!MultiByteToWideChar(CP_UTF8, MB_ERR_INVALID_CHARS, path, -1, wpath, 4096) ||
        !MultiByteToWideChar(CP_UTF8, 0, mode, -1, wmode, 8)) {
        errno = EINVAL;
        return NULL;
    }
    return _wfopen(wpath, wmode);
}
#else
#include <fcntl.h>
#include <unistd.h>
/* O_NONBLOCK: a FIFO (or a device) given as the file opens at once and is then refused as
 * not a regular file, instead of blocking the open until a writer comes */
static FILE *fopen_utf8(const char *path, const char *mode)
{
    (void)mode; /* always "rb" */
    int fd = open(path, O_RDONLY | O_NONBLOCK);
    if (fd < 0) return NULL;
    FILE *f = fdopen(fd, "rb");
    if (!f) close(fd);
    return f;
}
#endif

#define META_MAX 64 /* metadata lines kept; further ones are plain comments */
#define META_KEY 64

static const char *const COLS[FBC_TRAJ_COLS] = {"t", "x", "y", "xd", "yd", "xdd", "ydd",
                                                "q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "kappa"};
enum { T, X, Y, XD, YD, XDD, YDD, Q1, Q2, QD1, QD2, QDD1, QDD2, KAPPA };

struct fbc_trajectory {
    size_t n;
    double t0, dt;
    double *rows; /* n x FBC_TRAJ_COLS */
    int n_meta;
    char meta_key[META_MAX][META_KEY];
    char *meta_val[META_MAX]; /* allocated at load */
};

static double wrap_pi(double a) { return a - 2.0 * M_PI * floor((a + M_PI) / (2.0 * M_PI)); }

/* Validate the rows (finite, fixed period, q = IGM(x, y)); line_of maps a row to its
 * source line (NULL: rows are numbered from 1). Returns 0 or -1 with msg set. */
static int validate(const fbc_trajectory *tr, const size_t *line_of, const char *origin,
                    const fb_params *par, double tol, char *msg, size_t n)
{
    char where[96];
    if (!(tol > 0.0) || !isfinite(tol)) {
        snprintf(msg, n, "%s: tolerance tol_q = %g: must be finite and > 0", origin, tol);
        return -1;
    }
    if (fb_params_check(par, msg, n) != 0) return -1;
    if (tr->n < 2) {
        snprintf(msg, n, "%s: %zu sample(s): a trajectory needs at least 2", origin, tr->n);
        return -1;
    }
    const double dt = tr->rows[FBC_TRAJ_COLS] - tr->rows[0];
    for (size_t k = 0; k < tr->n; k++) {
        const double *r = tr->rows + k * FBC_TRAJ_COLS;
        if (line_of) snprintf(where, sizeof where, "%s:%zu", origin, line_of[k]);
        else snprintf(where, sizeof where, "%s: row %zu", origin, k + 1);
        for (int c = 0; c < FBC_TRAJ_COLS; c++) {
            if (!isfinite(r[c])) {
                snprintf(msg, n, "%s: column %d (%s) = %g: not finite", where, c + 1, COLS[c], r[c]);
                return -1;
            }
        }
        if (k > 0 && !(r[T] > r[T - FBC_TRAJ_COLS])) {
            snprintf(msg, n, "%s: column 1 (t) = %.9g: time not increasing (previous %.9g)", where,
                     r[T], r[T - FBC_TRAJ_COLS]);
            return -1;
        }
        const double t_exp = tr->rows[0] + (double)k * dt;
        if (fabs(r[T] - t_exp) > 1e-6 * dt + 1e-12 * fabs(t_exp)) {
            snprintf(msg, n, "%s: column 1 (t) = %.9g: not at the fixed period %.9g (expected %.9g)",
                     where, r[T], dt, t_exp);
            return -1;
        }
        const double C[2] = {r[X], r[Y]}, Cd[2] = {r[XD], r[YD]}, Cdd[2] = {r[XDD], r[YDD]};
        double p[4], pd[4], pdd[4];
        fb_status st = fbc_state_from_cartesian(par, C, Cd, Cdd, par->working_mode, p, pd, pdd);
        if (st != FB_OK) {
            snprintf(msg, n, "%s: columns 2-3 (x, y) = (%g, %g): reference outside the workspace: %s",
                     where, r[X], r[Y],
                     st == FB_ERR_SINGULAR ? "Type 1 singular (leg stretched or folded)"
                                           : fb_status_text(st));
            return -1;
        }
        for (int i = 0; i < 2; i++) {
            const double e = wrap_pi(r[Q1 + i] - p[i]);
            if (fabs(e) > tol) {
                snprintf(msg, n, "%s: column %d (%s) = %.9g: differs from IGM(x, y) = %.9g by %.3g rad "
                         "(tolerance %g)", where, Q1 + i + 1, COLS[Q1 + i], r[Q1 + i], p[i], e, tol);
                return -1;
            }
            /* rates: loose check (catches swapped or wrong columns, not rounding) */
            const double v[2] = {pd[i], pdd[i]}, g[2] = {r[QD1 + i], r[QDD1 + i]};
            const int col[2] = {QD1 + i, QDD1 + i};
            for (int j = 0; j < 2; j++) {
                if (fabs(g[j] - v[j]) > 1e-3 * (1.0 + fabs(v[j])) + 1e3 * tol * (1.0 + fabs(v[j]))) {
                    snprintf(msg, n, "%s: column %d (%s) = %.9g: inconsistent with the motion of C "
                             "(IGM gives %.9g)", where, col[j] + 1, COLS[col[j]], g[j], v[j]);
                    return -1;
                }
            }
        }
        const double kap = sin(p[3] - p[2]);
        if (fabs(r[KAPPA] - kap) > 1e-6 + tol) {
            snprintf(msg, n, "%s: column 14 (kappa) = %.9g: differs from the IGM's %.9g", where,
                     r[KAPPA], kap);
            return -1;
        }
    }
    return 0;
}

static fbc_trajectory *new_traj(void)
{
    fbc_trajectory *tr = calloc(1, sizeof *tr);
    return tr;
}

void fbc_trajectory_free(fbc_trajectory *tr)
{
    if (!tr) return;
    for (int i = 0; i < tr->n_meta; i++) free(tr->meta_val[i]);
    free(tr->rows);
    free(tr);
}

static int finish(fbc_trajectory *tr, const size_t *line_of, const char *origin,
                  const fb_params *par, double tol, char *msg, size_t n)
{
    if (validate(tr, line_of, origin, par, tol, msg, n) != 0) return -1;
    tr->t0 = tr->rows[0];
    tr->dt = tr->rows[FBC_TRAJ_COLS] - tr->rows[0];
    return 0;
}

fbc_trajectory *fbc_trajectory_from_rows(const double *rows, size_t n_rows, const fb_params *par,
                                         double tol_q, char *msg, size_t msg_len)
{
    fbc_trajectory *tr = new_traj();
    if (!tr || (n_rows && !(tr->rows = malloc(n_rows * FBC_TRAJ_COLS * sizeof(double))))) {
        snprintf(msg, msg_len, "trajectory: out of memory for %zu rows", n_rows);
        fbc_trajectory_free(tr);
        return NULL;
    }
    if (n_rows) memcpy(tr->rows, rows, n_rows * FBC_TRAJ_COLS * sizeof(double));
    tr->n = n_rows;
    if (finish(tr, NULL, "trajectory rows", par, tol_q, msg, msg_len) != 0) {
        fbc_trajectory_free(tr);
        return NULL;
    }
    return tr;
}

static const char *skip_ws(const char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    return s;
}

/* '# key = value' or '# key: value' (the planner's form) -> metadata; other comments
 * are ignored. The key ends at the first '=' or ':'. */
static void parse_meta(fbc_trajectory *tr, const char *s, size_t len)
{
    const char *eq = memchr(s, '=', len), *co = memchr(s, ':', len);
    const char *sep = !eq ? co : (!co ? eq : (eq < co ? eq : co));
    if (!sep || tr->n_meta >= META_MAX) return;
    const char *k = skip_ws(s + 1), *ke = sep;
    while (ke > k && isspace((unsigned char)ke[-1])) ke--;
    const char *v = skip_ws(sep + 1), *ve = s + len;
    if (v > ve) v = ve; /* skip_ws is not bounded by the line: "# key =  " at its end */
    while (ve > v && isspace((unsigned char)ve[-1])) ve--;
    if (ke == k || (size_t)(ke - k) >= META_KEY) return;
    char *val = malloc((size_t)(ve - v) + 1);
    if (!val) return; /* metadata is informative only */
    memcpy(val, v, (size_t)(ve - v));
    val[ve - v] = '\0';
    int i = tr->n_meta++;
    snprintf(tr->meta_key[i], META_KEY, "%.*s", (int)(ke - k), k);
    tr->meta_val[i] = val;
}

/* The header must be exactly the contract's column list (spaces around names allowed). */
static int check_header(const char *s, size_t len, const char *origin, size_t line, char *msg,
                        size_t n)
{
    const char *p = s, *end = s + len;
    for (int c = 0; c < FBC_TRAJ_COLS; c++) {
        p = skip_ws(p);
        const char *q = p;
        while (q < end && *q != ',') q++;
        const char *qe = q;
        while (qe > p && isspace((unsigned char)qe[-1])) qe--;
        size_t w = strlen(COLS[c]);
        if ((size_t)(qe - p) != w || strncmp(p, COLS[c], w) != 0) {
            snprintf(msg, n, "%s:%zu: column %d of the header is '%.*s', expected '%s' (header: %s)",
                     origin, line, c + 1, (int)(qe - p), p, COLS[c],
                     "t,x,y,xd,yd,xdd,ydd,q1,q2,qd1,qd2,qdd1,qdd2,kappa");
            return -1;
        }
        if (c < FBC_TRAJ_COLS - 1 && q >= end) {
            snprintf(msg, n, "%s:%zu: header has %d column(s), expected %d", origin, line, c + 1,
                     FBC_TRAJ_COLS);
            return -1;
        }
        p = q + 1;
    }
    if (p <= end) {
        snprintf(msg, n, "%s:%zu: header has more than %d columns", origin, line, FBC_TRAJ_COLS);
        return -1;
    }
    return 0;
}

static int parse_row(const char *s, size_t len, double *row, const char *origin, size_t line,
                     char *msg, size_t n)
{
    char buf[64];
    const char *p = s, *end = s + len;
    for (int c = 0; c < FBC_TRAJ_COLS; c++) {
        const char *q = p;
        while (q < end && *q != ',') q++;
        if (c < FBC_TRAJ_COLS - 1 && q >= end) {
            snprintf(msg, n, "%s:%zu: %d field(s), expected %d", origin, line, c + 1, FBC_TRAJ_COLS);
            return -1;
        }
        size_t w = (size_t)(q - p);
        if (w >= sizeof buf) w = sizeof buf - 1;
        memcpy(buf, p, w);
        buf[w] = '\0';
        char *e;
        errno = 0;
        const char *b = skip_ws(buf);
        double v = strtod(b, &e);
        while (*e == ' ' || *e == '\t' || *e == '\r') e++;
        if (e == b || *e != '\0') {
            snprintf(msg, n, "%s:%zu: column %d (%s) = '%s': not a number", origin, line, c + 1,
                     COLS[c], buf);
            return -1;
        }
        row[c] = v;
        p = q + 1;
    }
    if (p <= end) {
        snprintf(msg, n, "%s:%zu: more than %d fields", origin, line, FBC_TRAJ_COLS);
        return -1;
    }
    return 0;
}

/* CRC-32 as zlib's crc32() (reflected, polynomial 0xEDB88320), over len bytes. */
static unsigned long crc32_of(const char *data, size_t len)
{
    unsigned long table[256];
    for (unsigned long i = 0; i < 256; i++) {
        unsigned long c = i;
        for (int k = 0; k < 8; k++) c = (c & 1u) ? 0xEDB88320ul ^ (c >> 1) : c >> 1;
        table[i] = c;
    }
    unsigned long crc = 0xFFFFFFFFul;
    for (size_t i = 0; i < len; i++)
        crc = table[(crc ^ (unsigned char)data[i]) & 0xFFu] ^ (crc >> 8);
    return crc ^ 0xFFFFFFFFul;
}

/* Metadata value of key as a whole unsigned integer; 0 absent, 1 read, -1 malformed. */
static int meta_uint(const fbc_trajectory *tr, const char *key, unsigned long long *v)
{
    const char *s = fbc_trajectory_meta(tr, key);
    if (!s) return 0;
    char *e;
    errno = 0;
    *v = strtoull(s, &e, 10);
    return (e == s || *e != '\0' || errno != 0 || *s == '-') ? -1 : 1;
}

/* Whole or refused: rows + checksum (+ duration) when given, else the last row at rest.
 * data/data_len: every byte after the header line. */
static int check_complete(const fbc_trajectory *tr, const char *data, size_t data_len,
                          const char *origin, char *msg, size_t n)
{
    unsigned long long rows = 0, crc = 0;
    const int has_rows = meta_uint(tr, "rows", &rows), has_crc = meta_uint(tr, "data_crc32", &crc);
    if (has_rows || has_crc) {
        if (has_rows != 1 || has_crc != 1) {
            snprintf(msg, n, "%s: metadata rows = %s, data_crc32 = %s: both must be unsigned integers",
                     origin, fbc_trajectory_meta(tr, "rows") ? fbc_trajectory_meta(tr, "rows") : "(absent)",
                     fbc_trajectory_meta(tr, "data_crc32") ? fbc_trajectory_meta(tr, "data_crc32")
                                                           : "(absent)");
            return -1;
        }
        if (rows != tr->n) {
            snprintf(msg, n, "%s: incomplete: metadata rows = %llu, found %zu data rows", origin, rows,
                     tr->n);
            return -1;
        }
        const unsigned long got = crc32_of(data, data_len);
        if (crc != got) {
            snprintf(msg, n, "%s: data checksum mismatch: metadata data_crc32 = %llu, data gives %lu "
                     "(file altered or damaged)", origin, crc, got);
            return -1;
        }
    } else {
        static const int moving[] = {XD, YD, XDD, YDD, QD1, QD2, QDD1, QDD2};
        const double *last = tr->rows + (tr->n - 1) * FBC_TRAJ_COLS;
        for (size_t i = 0; i < sizeof moving / sizeof moving[0]; i++) {
            if (fabs(last[moving[i]]) > FBC_TRAJ_REST_TOL) {
                snprintf(msg, n, "%s: no rows/data_crc32 metadata and the last row (t = %g s) is not "
                         "at rest: %s = %g (|value| <= %g); a truncated file? (a file written by "
                         "hand must end at rest)", origin, last[T], COLS[moving[i]], last[moving[i]],
                         FBC_TRAJ_REST_TOL);
                return -1;
            }
        }
    }
    const char *ds = fbc_trajectory_meta(tr, "duration_s");
    if (ds) {
        char *e;
        const double dur = strtod(ds, &e);
        const double span = tr->rows[(tr->n - 1) * FBC_TRAJ_COLS] - tr->rows[0];
        if (e == ds || *e != '\0' || !(dur - tr->dt * (1 + 1e-6) < span)
            || !(span <= dur + 1e-9 * fmax(1.0, fabs(dur)))) {
            snprintf(msg, n, "%s: incomplete: metadata duration_s = %s, rows span %.9g s (period %g s)",
                     origin, ds, span, tr->dt);
            return -1;
        }
    }
    return 0;
}

fbc_trajectory *fbc_trajectory_parse(const char *text, const char *origin, const fb_params *par,
                                     double tol_q, char *msg, size_t msg_len)
{
    fbc_trajectory *tr = new_traj();
    size_t cap = 0, line = 0, *line_of = NULL;
    int have_header = 0;
    const char *data = NULL; /* first byte after the header line */
    if (!tr) goto oom;
    for (const char *s = text; *s;) {
        const char *e = strchr(s, '\n');
        size_t len = e ? (size_t)(e - s) : strlen(s);
        line++;
        size_t tl = len;
        while (tl > 0 && isspace((unsigned char)s[tl - 1])) tl--;
        const char *b = skip_ws(s);
        if (b >= s + tl) {
            /* blank line: ignored */
        } else if (*b == '#') {
            parse_meta(tr, b, tl - (size_t)(b - s));
        } else if (!have_header) {
            if (check_header(b, tl - (size_t)(b - s), origin, line, msg, msg_len) != 0) goto fail;
            have_header = 1;
            data = e ? e + 1 : s + len;
        } else {
            if (tr->n >= FBC_TRAJ_MAX_ROWS) {
                snprintf(msg, msg_len, "%s:%zu: more than %u data rows", origin, line,
                         FBC_TRAJ_MAX_ROWS);
                goto fail;
            }
            if (tr->n == cap) {
                cap = cap ? 2 * cap : 1024;
                if (cap > FBC_TRAJ_MAX_ROWS) cap = FBC_TRAJ_MAX_ROWS;
                double *r = realloc(tr->rows, cap * FBC_TRAJ_COLS * sizeof(double));
                size_t *l = realloc(line_of, cap * sizeof(size_t));
                if (r) tr->rows = r;
                if (l) line_of = l;
                if (!r || !l) goto oom;
            }
            if (parse_row(b, tl - (size_t)(b - s), tr->rows + tr->n * FBC_TRAJ_COLS, origin, line,
                          msg, msg_len) != 0)
                goto fail;
            line_of[tr->n++] = line;
        }
        s = e ? e + 1 : s + len;
    }
    if (!have_header) {
        snprintf(msg, msg_len, "%s:%zu: no header line (expected "
                 "t,x,y,xd,yd,xdd,ydd,q1,q2,qd1,qd2,qdd1,qdd2,kappa)", origin, line);
        goto fail;
    }
    if (finish(tr, line_of, origin, par, tol_q, msg, msg_len) != 0) goto fail;
    if (check_complete(tr, data, strlen(data), origin, msg, msg_len) != 0) goto fail;
    free(line_of);
    return tr;
oom:
    snprintf(msg, msg_len, "%s: out of memory", origin);
fail:
    free(line_of);
    fbc_trajectory_free(tr);
    return NULL;
}

fbc_trajectory *fbc_trajectory_load(const char *path, const fb_params *par, double tol_q,
                                    char *msg, size_t msg_len)
{
    FILE *f = fopen_utf8(path, "rb");
    if (!f) {
        snprintf(msg, msg_len, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    struct stat st;
    if (FIVEBAR_FSTAT(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        fclose(f);
        snprintf(msg, msg_len, "%s: not a regular file", path);
        return NULL;
    }
    if ((unsigned long long)st.st_size > FBC_TRAJ_MAX_BYTES) {
        fclose(f);
        snprintf(msg, msg_len, "%s: %lld bytes, more than the %u a trajectory file may have", path,
                 (long long)st.st_size, FBC_TRAJ_MAX_BYTES);
        return NULL;
    }
    char *buf = NULL;
    size_t len = 0, cap = 0, got;
    do {
        if (len > FBC_TRAJ_MAX_BYTES) { /* grew after fstat */
            free(buf);
            fclose(f);
            snprintf(msg, msg_len, "%s: more than %u bytes", path, FBC_TRAJ_MAX_BYTES);
            return NULL;
        }
        if (len + 65536 + 1 > cap) {
            cap = 2 * cap + 65536 + 1;
            char *b = realloc(buf, cap);
            if (!b) {
                free(buf);
                fclose(f);
                snprintf(msg, msg_len, "%s: out of memory", path);
                return NULL;
            }
            buf = b;
        }
        got = fread(buf + len, 1, cap - len - 1, f);
        len += got;
    } while (got > 0);
    int err = ferror(f);
    fclose(f);
    if (err) {
        free(buf);
        snprintf(msg, msg_len, "%s: read error", path);
        return NULL;
    }
    buf[len] = '\0';
    if (strlen(buf) != len) {
        free(buf);
        snprintf(msg, msg_len, "%s: contains a NUL byte: not a text file", path);
        return NULL;
    }
    fbc_trajectory *tr = fbc_trajectory_parse(buf, path, par, tol_q, msg, msg_len);
    free(buf);
    return tr;
}

size_t fbc_trajectory_length(const fbc_trajectory *tr) { return tr->n; }

double fbc_trajectory_period(const fbc_trajectory *tr) { return tr->dt; }

void fbc_trajectory_span(const fbc_trajectory *tr, double *t_first, double *t_last)
{
    *t_first = tr->t0;
    *t_last = tr->rows[(tr->n - 1) * FBC_TRAJ_COLS];
}

int fbc_trajectory_row(const fbc_trajectory *tr, size_t i, double *row)
{
    if (i >= tr->n) return -1;
    memcpy(row, tr->rows + i * FBC_TRAJ_COLS, FBC_TRAJ_COLS * sizeof(double));
    return 0;
}

const char *fbc_trajectory_meta(const fbc_trajectory *tr, const char *key)
{
    for (int i = 0; i < tr->n_meta; i++)
        if (strcmp(tr->meta_key[i], key) == 0) return tr->meta_val[i];
    return NULL;
}

/* Cubic Hermite on [0, 1] scaled by h: value from (y0, m0) and (y1, m1). */
static double hermite(double s, double h, double y0, double m0, double y1, double m1)
{
    const double s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * m0 + (-2 * s3 + 3 * s2) * y1
         + (s3 - s2) * h * m1;
}

static void at_rest(const double *r, fbc_reference *ref)
{
    ref->q[0] = r[Q1]; ref->q[1] = r[Q2];
    ref->x = r[X]; ref->y = r[Y]; ref->kappa = r[KAPPA];
    ref->qd[0] = ref->qd[1] = ref->qdd[0] = ref->qdd[1] = 0.0;
    ref->xd = ref->yd = ref->xdd = ref->ydd = 0.0;
}

int fbc_trajectory_eval(const fbc_trajectory *tr, double t, fbc_reference *ref)
{
    if (!isfinite(t)) return -1;
    const double t_last = tr->rows[(tr->n - 1) * FBC_TRAJ_COLS];
    if (t < tr->t0) { at_rest(tr->rows, ref); return 0; }
    if (t > t_last) { at_rest(tr->rows + (tr->n - 1) * FBC_TRAJ_COLS, ref); return 0; }
    double u = (t - tr->t0) / tr->dt;
    size_t k = (size_t)u;
    if (k > tr->n - 2) k = tr->n - 2;
    double s = u - (double)k;
    if (s > 1.0) s = 1.0;
    const double *a = tr->rows + k * FBC_TRAJ_COLS, *b = a + FBC_TRAJ_COLS, h = tr->dt;
    for (int i = 0; i < 2; i++) {
        ref->q[i] = hermite(s, h, a[Q1 + i], a[QD1 + i], b[Q1 + i], b[QD1 + i]);
        ref->qd[i] = hermite(s, h, a[QD1 + i], a[QDD1 + i], b[QD1 + i], b[QDD1 + i]);
        ref->qdd[i] = a[QDD1 + i] + s * (b[QDD1 + i] - a[QDD1 + i]);
    }
    ref->x = hermite(s, h, a[X], a[XD], b[X], b[XD]);
    ref->y = hermite(s, h, a[Y], a[YD], b[Y], b[YD]);
    ref->xd = hermite(s, h, a[XD], a[XDD], b[XD], b[XDD]);
    ref->yd = hermite(s, h, a[YD], a[YDD], b[YD], b[YDD]);
    ref->xdd = a[XDD] + s * (b[XDD] - a[XDD]);
    ref->ydd = a[YDD] + s * (b[YDD] - a[YDD]);
    ref->kappa = a[KAPPA] + s * (b[KAPPA] - a[KAPPA]);
    return 0;
}
