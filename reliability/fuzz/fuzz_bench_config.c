/* libFuzzer harness: the bench runtime's TOML config reader (bench_config_parse), on arbitrary
 * bytes. What it accepts must pass the controller's own configuration check (no value out of
 * range slips through to the runtime). toml++ 3.3.0 (Debian) reaches __builtin_unreachable() on
 * some non-ASCII input (marzer/tomlplusplus#190, #295): the reader refuses any non-ASCII or
 * control byte before toml++ sees the text, so everything is fuzzed. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bench_config.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text) return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    static bench_config cfg; /* large: keep it off the stack */
    char msg[1024];
    msg[0] = '\0';
    if (bench_config_parse(text, "fuzz.toml", "/nonexistent", &cfg, msg, sizeof msg) == 0) {
        char why[512];
        if (fbc_config_check(&cfg.ctrl, why, sizeof why) != 0) abort(); /* accepted a bad law */
        if (!(cfg.period > 0)) abort();
    } else if (msg[0] == '\0') {
        abort(); /* a refusal must say why */
    }
    free(text);
    return 0;
}
