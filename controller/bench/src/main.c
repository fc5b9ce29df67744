/* fivebar-bench: the bench runtime.
 *   fivebar-bench --config FILE --trajectory FILE.csv --log FILE [--allow-no-rt]
 *   fivebar-bench --check --config FILE     (cia402: dry run, never enables)
 * Loads the controller library's law and supervisor, opens the backend and checks
 * the start pose, then creates the log, enables the drives, runs the trajectory at
 * the control period and stops safely (torque ramp, drives disabled) on the end, a
 * fault or a stop signal. Exit status: 0 trajectory completed; 1 fault or signal
 * during the run; 2 bad command line, config or trajectory; 3 backend could not
 * start; 4 start pose mismatch (never enabled). Nothing fails before the first
 * cycle with a log written: the previous run's log is never replaced by such a run. */
#define _GNU_SOURCE
/* messages are composed from bounded parts; a truncated message is acceptable */
#pragma GCC diagnostic ignored "-Wformat-truncation"
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_backend.h"
#include "bench_config.h"
#include "bench_log.h"
#include "bench_rt.h"
#include "bench_signals.h"
#include "fivebar_controller.h"

enum { EXIT_DONE = 0, EXIT_FAULT = 1, EXIT_INPUT = 2, EXIT_BACKEND = 3, EXIT_MISMATCH = 4 };

static void usage(void) {
    fprintf(stderr, "usage: fivebar-bench --config FILE.toml --trajectory FILE.csv --log FILE.csv "
                    "[--allow-no-rt]\n       fivebar-bench --check --config FILE.toml\n");
}

/* Working mode of leg i seen in a measured pose: sign of q_i - angle(C - A_i) (the IGM's w_i). */
static int measured_working_mode(const fb_params *par, const bench_meas *m, int i) {
    double A[2];
    fb_base(par, i, A);
    double d = m->q[i] - atan2(m->y - A[1], m->x - A[0]);
    d = atan2(sin(d), cos(d));
    return d >= 0 ? 1 : -1;
}

/* The start check: measured pose = trajectory start (position, assembly and working modes). */
static int check_start(const bench_config *cfg, const bench_meas *m, const double q0[2], int am,
                       char *msg, size_t len) {
    for (int i = 0; i < 2; ++i) {
        double e = m->q[i] - q0[i];
        if (!(fabs(e) <= cfg->start_position_tol)) {
            snprintf(msg, len, "start pose mismatch: measured q%d = %.6f rad, trajectory starts at %.6f rad "
                     "(|error| %.6f > [start] position_tolerance = %g rad): drives not enabled",
                     i + 1, m->q[i], q0[i], fabs(e), cfg->start_position_tol);
            return -1;
        }
    }
    if (!m->has_pose && m->has_passive_angle) { /* cia402: the mode the passive encoder reads */
        const int a = fbc_passive_mode(&cfg->ctrl.model, m->q, m->passive_angle, NULL);
        if (a != am) {
            snprintf(msg, len, "start pose mismatch: the passive-joint sensor reads assembly mode %+d (phi1 = "
                     "%.6f rad), trajectory starts in %+d: drives not enabled (check [passive_sensor] polarity, "
                     "offset, measures)", a, m->passive_angle, am);
            return -1;
        }
    }
    if (m->has_pose) { /* the FMU also measures the passive side */
        int a = m->kappa >= 0 ? 1 : -1;
        if (a != am) {
            snprintf(msg, len, "start pose mismatch: measured assembly mode %+d (kappa = %.4f), trajectory "
                     "starts in %+d: drives not enabled", a, m->kappa, am);
            return -1;
        }
        for (int i = 0; i < 2; ++i) {
            int w = measured_working_mode(&cfg->ctrl.model, m, i);
            if (w != cfg->ctrl.model.working_mode[i]) {
                snprintf(msg, len, "start pose mismatch: leg %d in working mode %+d, the trajectory uses %+d: "
                         "drives not enabled", i + 1, w, cfg->ctrl.model.working_mode[i]);
                return -1;
            }
        }
    }
    return 0;
}

static void fill_record(bench_record *r, double t, const bench_meas *m, const fbc_output *o,
                        const double tau[2], int fault) {
    r->t = t;
    for (int i = 0; i < 2; ++i) {
        r->q[i] = m->q[i];
        r->qd[i] = m->qd[i];
        r->q_ref[i] = o->q_ref[i];
        r->qd_ref[i] = o->qd_ref[i];
        r->tau_demand[i] = o->tau_demand[i];
        r->tau[i] = tau[i];
    }
    r->x = m->has_pose ? m->x : o->x;
    r->y = m->has_pose ? m->y : o->y;
    r->kappa = m->has_pose ? m->kappa : o->kappa;
    r->x_ref = o->x_ref;
    r->y_ref = o->y_ref;
    r->kappa_ref = o->kappa_ref;
    r->model_weight = o->blend_weight;
    r->saturated = o->saturated[0] || o->saturated[1];
    r->fault_code = fault;
    r->mode_est = o->mode_est;
    r->mode_conf = o->mode_conf;
    r->mode_sensor = o->mode_sensor;
}

typedef struct {
    bench_cycle_stats total, window;
} run_stats;

/* Real-time set-up: SCHED_FIFO + mlockall, CPU affinity. The cia402 backend on a real bus
 * refuses to run without them unless --allow-no-rt; elsewhere a warning. 0, or -1 (printed). */
static int setup_realtime(const bench_config *cfg, int allow_no_rt) {
    char warn[256];
    if (cfg->cpu >= 0) {
        if (bench_rt_set_affinity(cfg->cpu, warn, sizeof warn) != 0) {
            fprintf(stderr, "fivebar-bench: error: config: %s: [run] cpu = %d: %s\n", cfg->source, cfg->cpu,
                    warn);
            return -1;
        }
    }
    if (bench_rt_setup(cfg->rt_priority, warn, sizeof warn) == 0) return 0;
    const int required = cfg->backend == BENCH_BACKEND_CIA402 && cfg->cia402.transport == BENCH_TRANSPORT_SOCKETCAN;
    if (required && !allow_no_rt) {
        fprintf(stderr, "fivebar-bench: error: real time is required for drives on a CAN bus and could not "
                "be set up: %s (run with the rights for SCHED_FIFO and mlockall, or pass --allow-no-rt "
                "to run without guarantees)\n", warn);
        return -1;
    }
    fprintf(stderr, "fivebar-bench: warning: running without real-time guarantees: %s\n", warn);
    return 0;
}

int main(int argc, char **argv) {
    const char *config_path = NULL, *traj_path = NULL, *log_path = NULL;
    int check = 0, allow_no_rt = 0;
    for (int i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--check") == 0) {
            check = 1;
            continue;
        }
        if (strcmp(argv[i], "--allow-no-rt") == 0) {
            allow_no_rt = 1;
            continue;
        }
        const char **slot = strcmp(argv[i], "--config") == 0       ? &config_path
                            : strcmp(argv[i], "--trajectory") == 0 ? &traj_path
                            : strcmp(argv[i], "--log") == 0        ? &log_path
                                                                   : NULL;
        if (!slot || i + 1 >= argc) {
            fprintf(stderr, "fivebar-bench: error: %s argument '%s'\n", slot ? "missing value after" : "unknown",
                    argv[i]);
            usage();
            return EXIT_INPUT;
        }
        *slot = argv[++i];
    }
    if (check ? !config_path : (!config_path || !traj_path || !log_path)) {
        fprintf(stderr, "fivebar-bench: error: %s\n", check ? "--check needs --config"
                                                            : "--config, --trajectory and --log are all required");
        usage();
        return EXIT_INPUT;
    }

    /* ---- everything is validated before anything is opened or enabled ---- */
    static bench_config cfg;
    char msg[512];
    if (bench_config_load(config_path, &cfg, msg, sizeof msg) != 0) {
        fprintf(stderr, "fivebar-bench: error: config: %s\n", msg);
        return EXIT_INPUT;
    }
    if (check) {
        if (cfg.backend != BENCH_BACKEND_CIA402) {
            fprintf(stderr, "fivebar-bench: error: --check: %s: [run] backend is not \"cia402\": nothing to "
                    "check on a bus\n", config_path);
            return EXIT_INPUT;
        }
        bench_signals_install();
        if (bench_cia402_check(&cfg, stdout, msg, sizeof msg) != 0) {
            fprintf(stderr, "fivebar-bench: error: --check: %s\n", msg);
            return EXIT_BACKEND;
        }
        fprintf(stderr, "fivebar-bench: check passed; no drive was enabled\n");
        return EXIT_DONE;
    }
    fbc_trajectory *traj = fbc_trajectory_load(traj_path, &cfg.ctrl.model, cfg.ctrl.traj_tol, msg, sizeof msg);
    if (!traj) {
        fprintf(stderr, "fivebar-bench: error: trajectory: %s\n", msg);
        return EXIT_INPUT;
    }
    double row0[FBC_TRAJ_COLS], t_first, t_last;
    fbc_trajectory_row(traj, 0, row0);
    fbc_trajectory_span(traj, &t_first, &t_last);
    const double q0[2] = {row0[7], row0[8]};
    const int am0 = row0[13] >= 0 ? 1 : -1;
    if (row0[13] == 0) {
        fprintf(stderr, "fivebar-bench: error: trajectory %s: starts on a Type 2 singularity (kappa = 0): "
                "its assembly mode is undefined\n", traj_path);
        fbc_trajectory_free(traj);
        return EXIT_INPUT;
    }
    if (cfg.start_assembly_mode && cfg.start_assembly_mode != am0) {
        fprintf(stderr, "fivebar-bench: error: config: %s: [start] assembly_mode = %d, but trajectory %s "
                "starts in assembly mode %d (kappa = %g)\n", config_path, cfg.start_assembly_mode,
                traj_path, am0, row0[13]);
        fbc_trajectory_free(traj);
        return EXIT_INPUT;
    }
    if (cfg.backend == BENCH_BACKEND_CIA402)
        for (int i = 0; i < 2; ++i)
            if (cfg.ctrl.tau_max[i] > cfg.cia402.max_torque[i]) {
                fprintf(stderr, "fivebar-bench: error: config: %s: [controller] tau_max = %g N.m exceeds "
                        "[cia402] max_torque = %g N.m (axis %d): the drive would clip torques the "
                        "controller believes applied\n", config_path, cfg.ctrl.tau_max[i],
                        cfg.cia402.max_torque[i], i + 1);
                fbc_trajectory_free(traj);
                return EXIT_INPUT;
            }
    fbc_controller *ctrl = fbc_create(&cfg.ctrl, traj, msg, sizeof msg);
    if (!ctrl) {
        fprintf(stderr, "fivebar-bench: error: controller: %s\n", msg);
        fbc_trajectory_free(traj);
        return EXIT_INPUT;
    }
#ifdef BENCH_FAULT_INJECTION
    /* test build only: a real SIGSEGV at this trajectory time, to test the fatal-signal path */
    const char *crash_env = getenv("FIVEBAR_BENCH_CRASH_AT");
    const double crash_at = crash_env ? atof(crash_env) : INFINITY;
#endif

    bench_signals_install();
    const int realtime = cfg.timing == BENCH_TIMING_REALTIME;
    if (realtime && setup_realtime(&cfg, allow_no_rt) != 0) {
        fbc_destroy(ctrl);
        fbc_trajectory_free(traj);
        return EXIT_BACKEND;
    }

    /* ---- backend: bring-up and start check, all before the log exists ---- */
    int fault = 0, exit_code = EXIT_DONE;
    char fault_msg[512] = "";
    bench_backend *be = cfg.backend == BENCH_BACKEND_FMU
                            ? bench_fmu_backend_open(&cfg, q0, am0, fault_msg, sizeof fault_msg)
                            : bench_cia402_backend_open(&cfg, fault_msg, sizeof fault_msg);
    bench_meas m;
    memset(&m, 0, sizeof m);
    if (!be) {
        fault = BENCH_FAULT_BACKEND;
        exit_code = EXIT_BACKEND;
    } else if ((fault = be->read_initial(be, &m, fault_msg, sizeof fault_msg)) != 0) {
        exit_code = EXIT_BACKEND;
    } else if (check_start(&cfg, &m, q0, am0, fault_msg, sizeof fault_msg) != 0) {
        fault = BENCH_FAULT_START_MISMATCH;
        exit_code = EXIT_MISMATCH;
    } else if (bench_signals_stop_requested()) {
        fault = BENCH_FAULT_SIGNAL;
        snprintf(fault_msg, sizeof fault_msg, "%s before enabling",
                 bench_signal_name(bench_signals_stop_requested()));
        exit_code = EXIT_FAULT;
    }
    bench_logger *lg = NULL;
    if (!fault) {
        lg = bench_log_open(log_path, (size_t)cfg.log_capacity, msg, sizeof msg);
        if (!lg) {
            fault = BENCH_FAULT_LOG;
            snprintf(fault_msg, sizeof fault_msg, "%s", msg);
            exit_code = EXIT_INPUT;
        }
    }
    if (fault) { /* before the first cycle: no log is written, the previous one stays */
        if (be) {
            be->disable(be);
            be->close(be);
        }
        fprintf(stderr, "fivebar-bench: error: %s%s (%s); no cycle ran, no log written\n",
                exit_code == EXIT_BACKEND ? "backend: " : "", fault_msg, bench_fault_name(fault));
        fbc_destroy(ctrl);
        fbc_trajectory_free(traj);
        return exit_code;
    }
    static run_stats st;
    bench_cycle_stats_reset(&st.total);
    bench_cycle_stats_reset(&st.window);
    if ((fault = be->enable(be, fault_msg, sizeof fault_msg)) != 0) exit_code = EXIT_FAULT;

    /* ---- the control loop ---- */
    double t_end = t_last + cfg.settle;
    if (fault == 0) {
        const double T = cfg.period;
        const int64_t period_ns = llround(T * 1e9);
        const int physical = cfg.backend != BENCH_BACKEND_FMU; /* time passes during an overrun */
        const int ramp_n = cfg.ramp_down > 0 ? (int)ceil(cfg.ramp_down / T - 1e-9) : 0;
        enum { RUN, RAMP } phase = RUN;
        int ramp_i = 0, done = 0;
        double tau[2] = {0, 0}, tau_ramp0[2] = {0, 0};
        fbc_output out;
        memset(&out, 0, sizeof out);
        double t = t_first;
        long k = 0;
        int64_t deadline = bench_now_ns() + period_ns, prev_wake = 0, next_print = 0;
        while (!done) {
            if (realtime) bench_sleep_until(deadline);
            int64_t wake = bench_now_ns();
            if (k > 0) {
                bench_stat_add(&st.total.period, (double)(wake - prev_wake) * 1e-9);
                bench_stat_add(&st.window.period, (double)(wake - prev_wake) * 1e-9);
            }
            if (realtime) {
                bench_stat_add(&st.total.latency, (double)(wake - deadline) * 1e-9);
                bench_stat_add(&st.window.latency, (double)(wake - deadline) * 1e-9);
            }
            prev_wake = wake;
            if (k == 0) next_print = wake + (int64_t)(cfg.stats_interval * 1e9);
#ifdef BENCH_FAULT_INJECTION
            if (t >= crash_at) raise(SIGSEGV);
#endif

            int rc = be->measure(be, realtime ? deadline : 0, &m, msg, sizeof msg);
            if (m.bus_latency >= 0) {
                bench_stat_add(&st.total.bus, m.bus_latency);
                bench_stat_add(&st.window.bus, m.bus_latency);
            }
            const int sig = bench_signals_stop_requested();
            if (rc) { /* the drives are not trustworthy: zero torque now, no ramp */
                fault = rc;
                snprintf(fault_msg, sizeof fault_msg, "t = %.4f s: %s", t, msg);
                tau[0] = tau[1] = 0;
                done = 1;
            } else if (phase == RUN && sig) {
                fault = BENCH_FAULT_SIGNAL;
                snprintf(fault_msg, sizeof fault_msg, "t = %.4f s: %s received: ramping to zero torque",
                         t, bench_signal_name(sig));
                phase = RAMP;
                memcpy(tau_ramp0, tau, sizeof tau);
            } else if (phase == RUN && bench_log_failed(lg)) {
                fault = BENCH_FAULT_LOG;
                snprintf(fault_msg, sizeof fault_msg, "t = %.4f s: writing the log failed: %s: ramping to "
                         "zero torque", t, strerror(bench_log_failed(lg)));
                phase = RAMP;
                memcpy(tau_ramp0, tau, sizeof tau);
            }
            if (m.stale) { /* the backend gave the last cycle complete on every axis */
                st.total.stale++;
                st.window.stale++;
                char note[256]; /* known on the first miss: node, cycle, what arrived */
                snprintf(note, sizeof note, "t = %.4f s: stale, the law holds the last complete cycle: %s", t,
                         m.stale_why);
                bench_log_note(lg, note);
                if (cfg.ctrl.mode.applied_torque) { /* of the held cycle, as q: never a fresh one */
                    snprintf(note, sizeof note, "t = %.4f s: stale: the estimator's applied torque = "
                             "(%.17g, %.17g) N.m, of the held cycle", t, m.tau_actual[0], m.tau_actual[1]);
                    bench_log_note(lg, note);
                }
            }
            if (!done && phase == RUN) {
                /* both backends read the sensor when the config has one (the fmu one from the
                 * plant, the cia402 one from 0x60E4); a missing reading is NaN: the controller's
                 * non-finite fault */
                if (cfg.ctrl.passive_sensor) fbc_set_passive_angle(ctrl, m.has_passive_angle ? m.passive_angle : NAN);
                /* the torque that acted over the last period (fmu: the plant's tauActed; cia402:
                 * 0x6077 of this SYNC, full layout) */
                if (cfg.ctrl.mode.applied_torque) fbc_set_applied_torque(ctrl, m.tau_actual);
                int fc = fbc_step(ctrl, t, m.q, m.qd, &out);
                memcpy(tau, out.tau, sizeof tau); /* zero on a controller fault */
                if (fc) {
                    fault = fc;
                    snprintf(fault_msg, sizeof fault_msg, "t = %.4f s: controller: %s", t, out.fault_message);
                    done = 1;
                } else if (t >= t_end - 0.5 * T) {
                    phase = RAMP; /* trajectory completed: ramp from the holding torque */
                    memcpy(tau_ramp0, tau, sizeof tau);
                }
            }
            if (!done && phase == RAMP) {
                ramp_i++;
                double s = ramp_n > 0 ? 1.0 - (double)ramp_i / ramp_n : 0.0;
                if (s <= 0) {
                    s = 0;
                    done = 1;
                }
                tau[0] = tau_ramp0[0] * s;
                tau[1] = tau_ramp0[1] * s;
            }
            if (!rc) {
                int arc = be->apply(be, tau, T, msg, sizeof msg);
                if (arc && !fault) {
                    fault = arc;
                    snprintf(fault_msg, sizeof fault_msg, "t = %.4f s: %s", t, msg);
                    tau[0] = tau[1] = 0;
                    done = 1;
                }
            }
            bench_record r;
            fill_record(&r, t, &m, &out, tau, fault);
            /* real time: never block, a full ring is a fault; free running: no deadline, so
             * wait for the writer (bounded: a writer stalled for 10 s is a fault too) */
            const int lost = realtime ? bench_log_push(lg, &r) : bench_log_push_wait(lg, &r, 10.0);
            if (lost != 0 && !fault) {
                fault = BENCH_FAULT_LOG;
                snprintf(fault_msg, sizeof fault_msg, "t = %.4f s: log ring full (log_capacity = %d)%s: "
                         "ramping to zero torque", t, cfg.log_capacity,
                         realtime ? "" : ", the writer stalled for 10 s");
                if (phase == RUN) {
                    phase = RAMP;
                    memcpy(tau_ramp0, tau, sizeof tau);
                }
            }
            int64_t end = bench_now_ns();
            bench_stat_add(&st.total.exec, (double)(end - wake) * 1e-9);
            bench_stat_add(&st.window.exec, (double)(end - wake) * 1e-9);
            st.total.cycles++;
            st.window.cycles++;
            int64_t skip = 0;
            if (realtime) {
                int64_t nd;
                skip = bench_next_deadline(&st.total, deadline, period_ns, end, &nd);
                st.window.overruns = st.total.overruns;
                st.window.skipped = st.total.skipped;
                deadline = nd;
            }
            if (end >= next_print) {
                char line[320], stats[288];
                bench_cycle_stats_format(&st.window, stats, sizeof stats);
                snprintf(line, sizeof line, "fivebar-bench: t=%.3f s %s", t, stats);
                bench_log_note(lg, line);
                bench_cycle_stats_reset(&st.window);
                next_print = end + (int64_t)(cfg.stats_interval * 1e9);
            }
            k += 1;
            t = t_first + (double)k * T;
            if (physical && skip) { /* real time went by: so does the trajectory */
                k += skip;
                t = t_first + (double)k * T;
            }
        }
        if (fault) exit_code = EXIT_FAULT;
    }

    /* ---- safe stop on every path: zero torque, drives disabled ---- */
    be->disable(be);
    be->close(be);
    char trailer[2048], stats[320];
    bench_cycle_stats_format(&st.total, stats, sizeof stats);
    uint64_t dropped = bench_log_dropped(lg);
    snprintf(trailer, sizeof trailer,
             "fivebar-bench backend=%s timing=%s period=%g s config=%s trajectory=%s\n"
             "stats %s\n"
             "log_dropped %llu\n"
             "result %s fault_code=%d fault=%s%s%s",
             cfg.backend == BENCH_BACKEND_FMU ? "fmu" : "cia402", realtime ? "realtime" : "free", cfg.period,
             config_path, traj_path, stats, (unsigned long long)dropped,
             fault ? "fault" : "completed", fault, fault ? bench_fault_name(fault) : "none",
             fault ? ": " : "", fault_msg);
    if (bench_log_close(lg, trailer) != 0) {
        fprintf(stderr, "fivebar-bench: error: writing the log %s failed\n", log_path);
        if (exit_code == EXIT_DONE) exit_code = EXIT_FAULT;
    }
    if (st.total.cycles > 0) fprintf(stderr, "fivebar-bench: %s\n", stats);
    if (fault)
        fprintf(stderr, "fivebar-bench: fault %d (%s): %s\n", fault, bench_fault_name(fault), fault_msg);
    else
        fprintf(stderr, "fivebar-bench: trajectory completed (t = %.4f s)\n", t_end);
    fbc_destroy(ctrl);
    fbc_trajectory_free(traj);
    return exit_code;
}
