// Shortest round-trip double -> text for the log (std::to_chars: ~3x faster than "%.17g",
// and strtod gives back the same double bit for bit).
#include "bench_log.h"

#include <charconv>

extern "C" char *bench_format_double(char *p, char *end, double x) {
    std::to_chars_result r = std::to_chars(p, end, x);
    return r.ec == std::errc() ? r.ptr : nullptr;
}

extern "C" char *bench_format_int(char *p, char *end, int x) {
    std::to_chars_result r = std::to_chars(p, end, x); // the text of "%d", without snprintf's parsing
    return r.ec == std::errc() ? r.ptr : nullptr;
}
