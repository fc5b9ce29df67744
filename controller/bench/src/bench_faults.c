/* Names of the bench's fault codes (see bench_backend.h). */
#include "bench_backend.h"
#include "fivebar_controller.h"

const char *bench_fault_name(int code) {
    switch (code) {
    case BENCH_FAULT_START_MISMATCH: return "start pose mismatch";
    case BENCH_FAULT_DRIVE_FAULT: return "drive fault";
    case BENCH_FAULT_PDO_LOST: return "TPDO lost";
    case BENCH_FAULT_HEARTBEAT: return "heartbeat lost";
    case BENCH_FAULT_BAD_MEASUREMENT: return "bad measurement";
    case BENCH_FAULT_EMCY: return "drive emergency";
    case BENCH_FAULT_SIGNAL: return "stopped by signal";
    case BENCH_FAULT_BACKEND: return "backend error";
    case BENCH_FAULT_LOG: return "log overflow";
    case BENCH_FAULT_DRIVE_STATE: return "drive left Operation Enabled";
    case BENCH_FAULT_ENABLE: return "drives not enabled";
    default: return fbc_fault_name(code);
    }
}
