/* The checks both FMI call-sequence drivers make (fmi2_sequence.c, fmi3_sequence.c): a call
 * returns the status expected, and an Error status comes with at least one new error log
 * message. The driver defines n_error_logs and counts in it, from its logger, the messages
 * logged with a status >= Error (fmi2Error and fmi3Error are both 3). */
#ifndef SEQUENCE_CHECKS_H
#define SEQUENCE_CHECKS_H

#include <stdio.h>

#define SEQ_ERROR_STATUS 3

#define EXPECT(call, want, what)                                                               \
    do {                                                                                       \
        int before_ = n_error_logs;                                                            \
        int got_ = (int)(call);                                                                \
        if (got_ != (int)(want)) {                                                             \
            fprintf(stderr, "FAILED: %s: status %d, expected %d (line %d)\n", what, got_,      \
                    (int)(want), __LINE__);                                                    \
            return 1;                                                                          \
        }                                                                                      \
        if (got_ >= SEQ_ERROR_STATUS && n_error_logs == before_) {                             \
            fprintf(stderr, "FAILED: %s: error status without a log message (line %d)\n",      \
                    what, __LINE__);                                                           \
            return 1;                                                                          \
        }                                                                                      \
    } while (0)

#define CHECK(cond, what)                                                                      \
    do {                                                                                       \
        if (!(cond)) {                                                                         \
            fprintf(stderr, "FAILED: %s (line %d)\n", what, __LINE__);                         \
            return 1;                                                                          \
        }                                                                                      \
    } while (0)

#endif
