/* libFuzzer harness: the controller's trajectory CSV reader (fbc_trajectory_parse), then
 * evaluation of whatever it accepted at, before and after its span. A reader that accepts
 * a file must give finite references inside it (the controller relies on it). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fivebar_controller.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text) return 0;
    memcpy(text, data, size);
    text[size] = '\0'; /* the reader takes a C string; embedded NULs end it early */
    fb_params par = fb_params_default();
    char msg[512];
    fbc_trajectory *tr = fbc_trajectory_parse(text, "fuzz.csv", &par, 1e-6, msg, sizeof msg);
    if (!tr) {
        if (!memchr(msg, '\0', sizeof msg) || msg[0] == '\0') abort(); /* a refusal must say why */
    } else {
        double t0, t1;
        fbc_trajectory_span(tr, &t0, &t1);
        const double ts[] = {t0 - 1.0, t0, 0.5 * (t0 + t1), t1, t1 + 1.0, NAN};
        for (size_t i = 0; i < sizeof ts / sizeof ts[0]; i++) {
            fbc_reference r;
            int rc = fbc_trajectory_eval(tr, ts[i], &r);
            if (isfinite(ts[i]) && (rc != 0 || !isfinite(r.q[0]) || !isfinite(r.q[1]) ||
                                    !isfinite(r.qd[0]) || !isfinite(r.qdd[1]) || !isfinite(r.kappa)))
                abort(); /* accepted file, non-finite reference */
        }
        double row[FBC_TRAJ_COLS];
        if (fbc_trajectory_row(tr, fbc_trajectory_length(tr), row) != -1) abort();
        (void)fbc_trajectory_meta(tr, "params");
        fbc_trajectory_free(tr);
    }
    free(text);
    return 0;
}
