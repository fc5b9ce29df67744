// TOML config -> bench_config (the only C++ of the runtime: Debian has no C TOML library).
// Every key is declared here with its kind, unit and range; anything else is rejected.
#include "bench_config.h"
#include "bench_bus.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <cerrno>
#include <stdexcept>
#include <string>
#include <vector>

#include <toml++/toml.h>

namespace {

struct ConfigError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// unit text -> factor to SI, per kind (same spelling as co_sim/scenario.py)
const std::map<std::string, std::map<std::string, double>> kUnits = {
    {"time", {{"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}}},
    {"angle", {{"rad", 1.0}, {"mrad", 1e-3}, {"urad", 1e-6}, {"deg", M_PI / 180.0}}},
    {"rate", {{"rad/s", 1.0}, {"1/s", 1.0}, {"Hz", 2.0 * M_PI}}},
    {"torque", {{"N.m", 1.0}, {"Nm", 1.0}, {"N m", 1.0}, {"mN.m", 1e-3}}},
    {"length", {{"m", 1.0}, {"mm", 1e-3}, {"um", 1e-6}}},
    {"mass", {{"kg", 1.0}, {"g", 1e-3}}},
    {"ratio", {{"", 1.0}, {"%", 1e-2}}},
    {"any", {{"", 1.0}}},  // plain SI number only
};

std::string fmt_node(const toml::node &n) {
    std::ostringstream s;
    if (auto str = n.as_string()) s << '"' << str->get() << '"';
    else n.visit([&](auto &&el) { s << el; });
    return s.str();
}

// One TOML table being read: remembers the keys used so the rest can be rejected.
class Section {
  public:
    Section(const toml::table *t, std::string name, std::string where)
        : t_(t), name_(std::move(name)), where_(std::move(where)) {}

    bool has(const std::string &key) const { return t_ && t_->contains(key); }

    [[noreturn]] void fail(const std::string &key, const std::string &why) const {
        std::string loc = where_;
        if (t_ && t_->contains(key)) {
            const auto &src = t_->get(key)->source();
            loc += ":" + std::to_string(src.begin.line);
        }
        throw ConfigError(loc + ": [" + name_ + "] " + key + why);
    }

    const toml::node *get(const std::string &key, bool required) {
        used_.insert(key);
        const toml::node *n = t_ ? t_->get(key) : nullptr;
        if (!n && required) fail(key, ": missing (required)");
        return n;
    }

    // A quantity: number in SI, or "<number> <unit>" of the given kind; range [lo, hi].
    double quantity_of(const toml::node &n, const std::string &key, const std::string &kind,
                       double lo, double hi, bool lo_open) {
        double x;
        if (auto v = n.value_exact<double>()) x = *v;
        else if (auto i = n.value_exact<int64_t>()) x = double(*i);
        else if (auto s = n.as_string()) {
            std::string text = s->get();
            size_t b = text.find_first_not_of(' '), e = text.find_last_not_of(' ');
            text = b == std::string::npos ? "" : text.substr(b, e - b + 1);
            std::string num = text, unit;
            size_t sp = text.find(' ');
            if (sp != std::string::npos) {
                num = text.substr(0, sp);
                unit = text.substr(sp + 1);
                size_t ub = unit.find_first_not_of(' ');
                unit = ub == std::string::npos ? "" : unit.substr(ub);
            } else if (!text.empty() && text.back() == '%') {
                num = text.substr(0, text.size() - 1);
                unit = "%";
            }
            char *end = nullptr;
            x = std::strtod(num.c_str(), &end);
            if (num.empty() || *end != '\0')
                fail(key, " = " + fmt_node(n) + ": not '<number> <unit>'");
            const auto &units = kUnits.at(kind);
            auto it = units.find(unit);
            if (it == units.end()) {
                std::string allowed;
                for (const auto &u : units)
                    if (!u.first.empty()) allowed += (allowed.empty() ? "'" : ", '") + u.first + "'";
                fail(key, " = " + fmt_node(n) + ": unit '" + unit + "' is wrong here" +
                              (allowed.empty() ? ", give a plain number" : ", use one of " + allowed));
            }
            x *= it->second;
        } else {
            fail(key, " = " + fmt_node(n) + ": must be a number or '<number> <unit>'");
        }
        if (!std::isfinite(x) || x < lo || x > hi || (lo_open && x == lo)) {
            char r[128];
            std::snprintf(r, sizeof r, ": out of range %s%g, %g]", lo_open ? "(" : "[", lo, hi);
            fail(key, " = " + fmt_node(n) + r);
        }
        return x;
    }

    double num(const std::string &key, const std::string &kind, double lo, double hi,
               bool lo_open = false, const double *def = nullptr) {
        const toml::node *n = get(key, def == nullptr);
        if (!n) return *def;
        return quantity_of(*n, key, kind, lo, hi, lo_open);
    }
    double num_d(const std::string &key, const std::string &kind, double lo, double hi, double def,
                 bool lo_open = false) {
        return num(key, kind, lo, hi, lo_open, &def);
    }

    // Two values (one per axis): a 2-array, or one scalar for both when allow_scalar.
    void pair(const std::string &key, const std::string &kind, double lo, double hi, bool lo_open,
              double out[2], bool required, bool allow_scalar = true) {
        const toml::node *n = get(key, required);
        if (!n) return;
        if (auto a = n->as_array()) {
            if (a->size() != 2) fail(key, " = " + fmt_node(*n) + ": needs 2 values (one per axis)");
            for (int i = 0; i < 2; ++i) out[i] = quantity_of(*a->get(i), key, kind, lo, hi, lo_open);
        } else if (allow_scalar) {
            out[0] = out[1] = quantity_of(*n, key, kind, lo, hi, lo_open);
        } else {
            fail(key, " = " + fmt_node(*n) + ": needs an array of 2 values (one per axis)");
        }
    }

    int64_t integer(const std::string &key, int64_t lo, int64_t hi, const int64_t *def) {
        const toml::node *n = get(key, def == nullptr);
        if (!n) return *def;
        return integer_of(*n, key, lo, hi);
    }
    int64_t integer_d(const std::string &key, int64_t lo, int64_t hi, int64_t def) {
        return integer(key, lo, hi, &def);
    }
    int64_t integer_of(const toml::node &n, const std::string &key, int64_t lo, int64_t hi) {
        auto v = n.value_exact<int64_t>();
        if (!v) fail(key, " = " + fmt_node(n) + ": must be an integer");
        if (*v < lo || *v > hi)
            fail(key, " = " + fmt_node(n) + ": out of range [" + std::to_string(lo) + ", " +
                          std::to_string(hi) + "]");
        return *v;
    }

    bool boolean(const std::string &key, bool def) {
        const toml::node *n = get(key, false);
        if (!n) return def;
        auto v = n->value_exact<bool>();
        if (!v) fail(key, " = " + fmt_node(*n) + ": must be true or false");
        return *v;
    }

    std::string str(const std::string &key, const std::vector<std::string> &choices,
                    const char *def) {
        const toml::node *n = get(key, def == nullptr);
        if (!n) return def;
        auto s = n->as_string();
        if (!s) fail(key, " = " + fmt_node(*n) + ": must be a string");
        std::string v = s->get();
        if (!choices.empty()) {
            bool ok = false;
            std::string all;
            for (const auto &c : choices) {
                ok |= c == v;
                all += (all.empty() ? "" : ", ") + c;
            }
            if (!ok) fail(key, " = \"" + v + "\": must be one of " + all);
        }
        return v;
    }

    int mode(const std::string &key) {  // +1 / -1, 0 when absent
        const toml::node *n = get(key, false);
        if (!n) return 0;
        int64_t m = integer_of(*n, key, -1, 1);
        if (m == 0) fail(key, " = 0: must be +1 or -1");
        return int(m);
    }

    const toml::table *subtable(const std::string &key) {
        const toml::node *n = get(key, false);
        if (!n) return nullptr;
        if (!n->is_table()) fail(key, " must be a table [" + name_ + "." + key + "]");
        return n->as_table();
    }

    // Everything not read is unknown: name it.
    void finish() const {
        if (!t_) return;
        for (const auto &[k, v] : *t_) {
            std::string key(k.str());
            if (!used_.count(key)) {
                std::string known;
                for (const auto &u : used_) known += (known.empty() ? "" : ", ") + u;
                fail(key, ": unknown key (known: " + known + ")");
            }
        }
    }

  private:
    const toml::table *t_;
    std::string name_, where_;
    std::set<std::string> used_;
};

void copy_str(char *dst, size_t n, const std::string &s, Section &sec, const std::string &key) {
    if (s.size() >= n) sec.fail(key, " = \"" + s + "\": longer than " + std::to_string(n - 1) + " characters");
    std::memcpy(dst, s.c_str(), s.size() + 1);
}

void parse_model(Section &m, fb_params &p) {
    // Overrides of the controller's own robot parameters (defaults: fivebar.toml).
    p.d = m.num_d("d", "length", 0, 10, p.d, true);
    p.l1 = m.num_d("l1", "length", 0, 10, p.l1, true);
    p.l2 = m.num_d("l2", "length", 0, 10, p.l2, true);
    p.I1 = m.num_d("I1", "any", 0, 1e3, p.I1, true);
    p.m1 = m.num_d("m1", "mass", 0, 1e3, p.m1);
    p.s1 = m.num_d("s1", "length", 0, 10, p.s1);
    p.m2 = m.num_d("m2", "mass", 0, 1e3, p.m2);
    p.s2 = m.num_d("s2", "length", 0, 10, p.s2);
    p.I2 = m.num_d("I2", "any", 0, 1e3, p.I2);
    p.mp = m.num_d("mp", "mass", 0, 1e3, p.mp);
    p.fv = m.num_d("fv", "any", 0, 1e3, p.fv);
    p.fc = m.num_d("fc", "torque", 0, 1e3, p.fc);
    p.v_smooth = m.num_d("v_smooth", "rate", 0, 1e3, p.v_smooth, true);
    p.g = m.num_d("g", "any", 0, 100, p.g);
    p.tilt = m.num_d("tilt", "angle", -M_PI, M_PI, p.tilt);
    m.finish();
}

void parse_controller(Section &c, fbc_config &k, const std::string &where) {
    std::string v = c.str("variant", {"full", "simplified", "multimodel"}, nullptr);
    k.variant = v == "full" ? FBC_VARIANT_FULL
              : v == "simplified" ? FBC_VARIANT_SIMPLIFIED : FBC_VARIANT_MULTIMODEL;
    // Gains: (wn, zeta) or (kp, kd); never defaulted, a bench must say what it runs.
    bool by_wn = c.has("wn") || c.has("zeta"), by_k = c.has("kp") || c.has("kd");
    if (by_wn && by_k) c.fail(c.has("kp") ? "kp" : "kd", ": give the gains either as wn/zeta or as kp/kd, not both");
    if (by_k) {
        c.pair("kp", "any", 0, 1e9, true, k.kp, true);
        c.pair("kd", "rate", 0, 1e6, true, k.kd, true);
    } else {
        double wn = c.num("wn", "rate", 0, 1e5, true);
        double zeta = c.num("zeta", "ratio", 0, 100, true);
        char msg[256];
        if (fbc_config_set_gains(&k, wn, zeta, msg, sizeof msg) != 0) c.fail("wn", std::string(": ") + msg);
    }
    k.kappa_on = c.num_d("kappa_on", "ratio", 0, 1, k.kappa_on);
    k.kappa_off = c.num_d("kappa_off", "ratio", 0, 1, k.kappa_off);
    k.blend = c.boolean("blend", k.blend != 0) ? 1 : 0;
    c.pair("tau_max", "torque", 0, 1e4, true, k.tau_max, false);
    c.pair("q_min", "angle", -20, 20, false, k.q_min, false, false);
    c.pair("q_max", "angle", -20, 20, false, k.q_max, false, false);
    c.pair("qd_max", "rate", 0, 1e4, true, k.qd_max, false);
    k.following_error_max = c.num_d("following_error_max", "angle", 0, 10, k.following_error_max, true);
    k.type1_min = c.num_d("type1_min", "ratio", 0, 1, k.type1_min);
    k.b1b2_min = c.num_d("b1b2_min", "length", 0, 1, k.b1b2_min);
    k.traj_tol = c.num_d("traj_tol", "angle", 0, 1, k.traj_tol, true);
    k.ff_advance = c.num_d("ff_advance", "time", 0, 0.1, k.ff_advance);
    k.stale_steps = int(c.integer_d("stale_steps", 0, 1000000, k.stale_steps));
    k.stale_qd_ref_min = c.num_d("stale_qd_ref_min", "rate", 0, 1e4, k.stale_qd_ref_min);
    const toml::table *mt = c.subtable("model");
    Section m(mt, "controller.model", where);
    parse_model(m, k.model);
    c.finish();
    char msg[256];
    if (fbc_config_check(&k, msg, sizeof msg) != 0)
        throw ConfigError(where + ": [controller] " + msg);
}

// [estimator]: the assembly-mode estimator and failed-crossing supervision (fault 12), with
// co_sim's scenario names; absent keys keep the library's defaults (off).
void parse_estimator(Section &e, fbc_config &k, const std::string &where) {
    k.mode_estimator = e.boolean("enabled", k.mode_estimator != 0) ? 1 : 0;
    fbc_mode_config &m = k.mode;
    m.window = int(e.integer_d("window", 4, FBC_MODE_MAX_WINDOW, m.window));
    m.sigma_q = e.num_d("sigma_q", "angle", 0, 1, m.sigma_q);
    m.decide_llr = e.num_d("decide_llr", "ratio", 0, 1e6, m.decide_llr, true);
    m.kappa_band = e.num_d("kappa_band", "ratio", 0, 1, m.kappa_band, true);
    m.delay_steps = int(e.integer_d("delay_steps", 0, FBC_MODE_MAX_DELAY - 1, m.delay_steps));
    m.fit_extra = int(e.integer_d("fit_extra", 0, 3, m.fit_extra));
    m.confirm = int(e.integer_d("confirm", 1, FBC_MODE_MAX_WINDOW, m.confirm));
    m.certain_kappa = e.num_d("certain_kappa", "ratio", 0, 1, m.certain_kappa, true);
    k.mode_ref_margin = e.num_d("ref_margin", "ratio", 0, 1, k.mode_ref_margin);
    k.mode_certain_margin = e.num_d("certain_margin", "ratio", 0, 1, k.mode_certain_margin);
    k.mode_certain_horizon = e.num_d("certain_horizon", "time", 0, 10, k.mode_certain_horizon);
    const char *react = k.failed_crossing_reaction == FBC_REACT_HOLD ? "hold" : "stop";
    k.failed_crossing_reaction = e.str("reaction", {"stop", "hold"}, react) == "hold" ? FBC_REACT_HOLD
                                                                                     : FBC_REACT_STOP;
    k.passive_sensor = e.boolean("passive_sensor", k.passive_sensor != 0) ? 1 : 0;
    // the drives' measured torque (fmu: the plant's tauActed; cia402: 0x6077) instead of the
    // delayed commands
    m.applied_torque = e.boolean("applied_torque", m.applied_torque != 0) ? 1 : 0;
    const char *decision = m.decision == FBC_DECIDE_SEQUENTIAL ? "sequential" : "window";
    m.decision = e.str("decision", {"window", "sequential"}, decision) == "sequential"
                     ? FBC_DECIDE_SEQUENTIAL : FBC_DECIDE_WINDOW;
    e.finish();
    char msg[256];
    if (fbc_config_check(&k, msg, sizeof msg) != 0)
        throw ConfigError(where + ": [estimator] " + msg);
}

void parse_fmu(Section &f, bench_fmu_config &fmu, const std::string &base_dir) {
    std::string path = f.str("path", {}, nullptr);
    if (!path.empty() && path[0] != '/' && !base_dir.empty()) path = base_dir + "/" + path;
    copy_str(fmu.path, sizeof fmu.path, path, f, "path");
    fmu.delay_steps = int(f.integer_d("delay_steps", 0, 100, 1));
    fmu.encoder_counts = double(f.integer_d("encoder_counts", 0, int64_t(1) << 40, 0));
    fmu.velocity_difference = f.str("velocity", {"plant", "difference"}, "plant") == "difference";
    if (f.has("q0")) {
        f.pair("q0", "angle", -20, 20, false, fmu.q0, true, false);
        fmu.has_q0 = 1;
    }
    fmu.assembly_mode0 = f.mode("assembly_mode0");
    if (const toml::table *pt = f.subtable("parameters")) {
        Section p(pt, "fmu.parameters", "");
        for (const auto &[k, v] : *pt) {
            std::string key(k.str());
            if (fmu.n_params >= 16) f.fail("parameters", ": more than 16 entries");
            copy_str(fmu.param_name[fmu.n_params], sizeof fmu.param_name[0], key, f, "parameters." + key);
            fmu.param_value[fmu.n_params] = p.quantity_of(v, key, "any", -1e300, 1e300, false);
            fmu.n_params++;
        }
    }
    f.finish();
}

// Unsigned 32-bit integers per axis (identity objects): a 2-array of integers, hex allowed.
bool id_pair(Section &c, const std::string &key, unsigned long out[2]) {
    const toml::node *n = c.get(key, false);
    if (!n) return false;
    auto a = n->as_array();
    if (!a || a->size() != 2) c.fail(key, ": needs an array of 2 integers (one per drive, e.g. 0x0000009A)");
    for (int i = 0; i < 2; ++i) out[i] = (unsigned long)c.integer_of(*a->get(i), key, 0, 0xFFFFFFFFLL);
    return true;
}

// Per-axis strings from a fixed list: one string for both, or a 2-array.
void choice_pair(Section &c, const std::string &key, const std::vector<std::string> &choices, int out[2]) {
    const toml::node *n = c.get(key, false);
    if (!n) return;
    auto pick = [&](const toml::node &v) {
        auto s = v.as_string();
        std::string all;
        for (const auto &ch : choices) all += (all.empty() ? "" : ", ") + ch;
        if (s)
            for (size_t k = 0; k < choices.size(); ++k)
                if (choices[k] == s->get()) return int(k);
        c.fail(key, " = " + fmt_node(v) + ": must be one of " + all);
    };
    if (auto a = n->as_array()) {
        if (a->size() != 2) c.fail(key, " = " + fmt_node(*n) + ": needs 2 values (one per axis)");
        for (int i = 0; i < 2; ++i) out[i] = pick(*a->get(i));
    } else {
        out[0] = out[1] = pick(*n);
    }
}

void parse_sdo_writes(Section &c, bench_cia402_config &d, const std::string &where) {
    const toml::node *n = c.get("sdo", false);
    if (!n) return;
    auto arr = n->as_array();
    if (!arr) c.fail("sdo", ": must be an array of tables [[cia402.sdo]] (node, index, sub, type, value)");
    for (size_t k = 0; k < arr->size(); ++k) {
        auto t = arr->get(k)->as_table();
        std::string name = "cia402.sdo[" + std::to_string(k) + "]";
        if (!t) c.fail("sdo", ": entry " + std::to_string(k) + " is not a table");
        if (d.n_sdo >= BENCH_MAX_SDO_WRITES) c.fail("sdo", ": more than " + std::to_string(BENCH_MAX_SDO_WRITES) + " entries");
        Section e(t, name, where);
        bench_sdo_write &w = d.sdo[d.n_sdo];
        w.node = int(e.integer("node", 1, 127, nullptr));
        if (w.node != d.node_id[0] && w.node != d.node_id[1])
            e.fail("node", " = " + std::to_string(w.node) + ": not one of node_ids");
        w.index = int(e.integer("index", 0x1000, 0xFFFF, nullptr));
        if (w.index >= 0x1400 && w.index <= 0x1BFF)
            e.fail("index", ": PDO parameters are the master's (the PDO layout), not a vendor write");
        w.sub = int(e.integer("sub", 0, 255, nullptr));
        std::string ty = e.str("type", {"u8", "u16", "u32", "i8", "i16", "i32"}, nullptr);
        w.size = ty.substr(1) == "8" ? 1 : ty.substr(1) == "16" ? 2 : 4;
        w.is_signed = ty[0] == 'i';
        const int64_t bits = 8 * w.size;
        const int64_t lo = w.is_signed ? -(int64_t(1) << (bits - 1)) : 0;
        const int64_t hi = w.is_signed ? (int64_t(1) << (bits - 1)) - 1 : (int64_t(1) << bits) - 1;
        w.value = (long long)e.integer("value", lo, hi, nullptr);
        e.finish();
        d.n_sdo++;
    }
}

// Returns whether an over-budget bus is refused (bus_check), checked once the passive sensor is known.
bool parse_cia402(Section &c, bench_cia402_config &d, double period, const std::string &where) {
    std::string tr = c.str("transport", {"udp", "socketcan"}, nullptr);
    d.transport = tr == "udp" ? BENCH_TRANSPORT_UDP : BENCH_TRANSPORT_SOCKETCAN;
    copy_str(d.interface, sizeof d.interface, c.str("interface", {}, "can0"), c, "interface");
    bool udp = d.transport == BENCH_TRANSPORT_UDP;
    const int64_t *req = nullptr, zero = 0;
    d.udp_port = int(c.integer("udp_port", udp ? 1024 : 0, 65535, udp ? req : &zero));
    d.udp_peer_port = int(c.integer("udp_peer_port", udp ? 1024 : 0, 65535, udp ? req : &zero));
    if (udp && d.udp_port == d.udp_peer_port) c.fail("udp_peer_port", " = " + std::to_string(d.udp_port) + ": equals udp_port");
    const toml::node *ids = c.get("node_ids", true);
    auto a = ids->as_array();
    if (!a || a->size() != 2) c.fail("node_ids", ": needs an array of 2 node ids");
    for (int i = 0; i < 2; ++i) d.node_id[i] = int(c.integer_of(*a->get(i), "node_ids", 1, 127));
    if (d.node_id[0] == d.node_id[1]) c.fail("node_ids", ": the two drives need different node ids");
    // identity (0x1018), checked before anything is written; device type 0x1000 is always checked
    d.has_vendor_id = id_pair(c, "vendor_id", d.vendor_id);
    d.has_product_code = id_pair(c, "product_code", d.product_code);
    d.has_revision = id_pair(c, "revision", d.revision);
    // units, per axis
    c.pair("counts_per_rev", "any", 1, 1e12, false, d.counts_per_rev, true);
    d.gear_ratio[0] = d.gear_ratio[1] = 1.0;
    c.pair("gear_ratio", "ratio", 1e-3, 1e4, false, d.gear_ratio, false);
    c.pair("position_offset", "angle", -20, 20, false, d.position_offset, false);
    d.polarity[0] = d.polarity[1] = 1;
    if (const toml::node *pn = c.get("polarity", false)) {
        auto pa = pn->as_array();
        if (!pa || pa->size() != 2) c.fail("polarity", ": needs an array of 2 values, +1 or -1 (one per axis)");
        for (int i = 0; i < 2; ++i) {
            d.polarity[i] = int(c.integer_of(*pa->get(i), "polarity", -1, 1));
            if (d.polarity[i] == 0) c.fail("polarity", ": 0 is not a polarity (+1 or -1)");
        }
    }
    int vsrc[2] = {0, 0};
    choice_pair(c, "velocity_source", {"drive", "difference"}, vsrc);
    for (int i = 0; i < 2; ++i) d.velocity_from_drive[i] = vsrc[i] == 0;
    int vu[2] = {0, 0};
    choice_pair(c, "velocity_unit", {"counts/s", "0.1 counts/s", "rpm", "0.1 rpm", "0.01 rpm", "0.001 rpm"}, vu);
    for (int i = 0; i < 2; ++i) d.velocity_unit[i] = bench_velocity_unit(vu[i]);
    c.pair("rated_torque", "torque", 0, 1e4, true, d.rated_torque, false);
    int ru[2] = {0, 0};
    choice_pair(c, "rated_torque_unit", {"mN.m", "uN.m"}, ru);
    for (int i = 0; i < 2; ++i) d.rated_torque_unit[i] = bench_rated_unit(ru[i]);
    c.pair("max_torque", "torque", 0, 1e4, true, d.max_torque, true);
    // bus and PDO layout
    d.bit_rate = c.num_d("bit_rate", "any", 1e4, 1e6, 1e6);
    d.pdo_layout = c.str("pdo_layout", {"compact", "full"}, "compact") == "full" ? 1 : 0;
    d.status_inhibit = c.num_d("status_inhibit", "time", 0, 6.5535, 0.01);
    d.status_event_timer = c.num_d("status_event_timer", "time", 0, 65.535, 0.1);
    // fail-safe: the master's heartbeat, consumed by the drives (0x1016), and their reaction
    d.master_node_id = int(c.integer_d("master_node_id", 1, 127, 127));
    for (int i = 0; i < 2; ++i)
        if (d.master_node_id == d.node_id[i]) c.fail("master_node_id", " = " + std::to_string(d.master_node_id) + ": a drive has this node id");
    d.master_heartbeat_period = c.num_d("master_heartbeat_period", "time", period, 1.0, std::max(period, 0.01));
    d.drive_heartbeat_timeout = c.num_d("drive_heartbeat_timeout", "time", 0, 65.535, 3 * d.master_heartbeat_period);
    if (d.drive_heartbeat_timeout > 0 && d.drive_heartbeat_timeout < 2 * d.master_heartbeat_period)
        c.fail("drive_heartbeat_timeout", ": below 2 x master_heartbeat_period: one late heartbeat would stop the drives");
    if (d.drive_heartbeat_timeout > 0 && d.drive_heartbeat_timeout < 1e-3)
        c.fail("drive_heartbeat_timeout", ": 0x1016 counts whole milliseconds (0 = no consumer)");
    d.abort_connection_option = int(c.integer_d("abort_connection_option", -32768, 3, 3));
    d.quick_stop_option = int(c.integer_d("quick_stop_option", -32768, 8, 2));
    d.sync_window = c.num_d("sync_window", "time", 0, period, 0);
    d.rpdo_timeout = c.num_d("rpdo_timeout", "time", 0, 65.535, 0);
    if (d.rpdo_timeout > 0 && d.rpdo_timeout < 3 * period)
        c.fail("rpdo_timeout", ": below 3 x period: one late RPDO would stop the drives");
    if (d.rpdo_timeout > 0 && d.rpdo_timeout < 1e-3)
        c.fail("rpdo_timeout", ": 0x1400:5 counts whole milliseconds (0 = not written)");
    d.write_interpolation_period = c.boolean("interpolation_period", true) ? 1 : 0;
    d.heartbeat_period = c.num_d("heartbeat_period", "time", 1e-3, 65.535, 0.02);
    d.heartbeat_timeout = c.num_d("heartbeat_timeout", "time", 1e-3, 600, 3 * d.heartbeat_period);
    if (d.heartbeat_timeout <= d.heartbeat_period)
        c.fail("heartbeat_timeout", ": must exceed heartbeat_period");
    d.boot_timeout = c.num_d("boot_timeout", "time", 1e-3, 600, 5.0);
    d.sdo_timeout = c.num_d("sdo_timeout", "time", 1e-3, 60, 0.2);
    d.enable_timeout = c.num_d("enable_timeout", "time", 1e-3, 60, 1.0);
    d.tpdo_timeout = c.num_d("tpdo_timeout", "time", 1e-5, 10, 0.1);
    d.tpdo_window = c.num_d("tpdo_window", "ratio", 0, 1, 0.7, true);
    if (d.tpdo_window >= 1) c.fail("tpdo_window", ": must be below 1 (a share of the period)");
    d.tpdo_max_missed = int(c.integer_d("tpdo_max_missed", 1, 1000, 3));
    d.fault_reset = c.boolean("fault_reset", false) ? 1 : 0;
    if (const toml::node *hm = c.get("homing_method", false)) {
        auto ha = hm->as_array();
        if (!ha || ha->size() != 2) c.fail("homing_method", ": needs an array of 2 methods (0x6098, one per drive)");
        for (int i = 0; i < 2; ++i) d.homing_method[i] = int(c.integer_of(*ha->get(i), "homing_method", -128, 127));
        d.homing = 1;
        c.pair("home_position", "angle", -20, 20, false, d.home_position, true, false);
        d.homing_timeout = c.num_d("homing_timeout", "time", 1e-3, 600, 30.0);
    } else if (c.has("home_position") || c.has("homing_timeout")) {
        c.fail(c.has("home_position") ? "home_position" : "homing_timeout", ": only with homing_method");
    }
    bool check_bus = c.str("bus_check", {"refuse", "warn"}, "refuse") == "refuse";
    parse_sdo_writes(c, d, where);
    c.finish();
    return check_bus;
}

// The bus budget of the PDO layout, the passive encoder's TPDO included.
void check_bus_budget(Section &c, const bench_cia402_config &d, double period, bool refuse,
                      const std::string &where) {
    bench_bus_budget b;
    char why[512];
    if (bench_bus_budget_compute(&d, period, &b, why, sizeof why) != 0) {
        if (refuse) c.fail("pdo_layout", std::string(": the bus does not fit the cycle: ") + why +
                                             " (bus_check = \"warn\" runs it anyway, for tests)");
        std::fprintf(stderr, "fivebar-bench: warning: %s: bus over budget: %s\n", where.c_str(), why);
    }
}

// [passive_sensor]: the encoder of distal joint 1, there exactly when [estimator] passive_sensor
// = true (a sensor described but not used, or used but not described, is a config error).
// fmu backend: the plant's phi[1] through an encoder of counts_per_rev (0 = exact). cia402
// backend: the auxiliary encoder input of drive `node`, its 0x60E4:subindex mapped in TPDO3.
void parse_passive(Section &est, Section &p, bool given, bench_config &cfg, const std::string &where) {
    cfg.passive.polarity = 1;
    if (!cfg.ctrl.passive_sensor) {
        if (given) throw ConfigError(where + ": [passive_sensor] is given but [estimator] passive_sensor is not "
                                     "true (the sensor would be ignored): set passive_sensor = true or remove it");
        return;
    }
    const bool cia = cfg.backend == BENCH_BACKEND_CIA402;
    if (!given) est.fail("passive_sensor", cia ? " = true: needs a [passive_sensor] table with node (the drive whose "
                                                 "auxiliary encoder input reads distal joint 1) and counts_per_rev"
                                               : " = true: needs a [passive_sensor] table with counts_per_rev (the "
                                                 "passive encoder's counts per revolution, 0 = exact)");
    if (!cia) {
        for (const char *key : {"node", "subindex", "polarity", "offset", "measures"})
            if (p.has(key)) p.fail(key, ": only with backend = \"cia402\" (the fmu backend reads the plant's phi[1] "
                                        "itself, through counts_per_rev)");
        cfg.passive.counts_per_rev = double(p.integer("counts_per_rev", 0, int64_t(1) << 40, nullptr));
        p.finish();
        return;
    }
    bench_cia402_config &d = cfg.cia402;
    const int node = int(p.integer("node", 1, 127, nullptr));
    if (node != d.node_id[0] && node != d.node_id[1])
        p.fail("node", " = " + std::to_string(node) + ": not one of [cia402] node_ids (" +
                           std::to_string(d.node_id[0]) + ", " + std::to_string(d.node_id[1]) +
                           "): the passive encoder is read by one of the two drives");
    d.passive_node = node;
    d.passive_sub = int(p.integer_d("subindex", 1, 254, 1));
    // a drive reports integer counts of 0x60E4 (its position units): no exact reading here
    cfg.passive.counts_per_rev = double(p.integer("counts_per_rev", 1, int64_t(1) << 31, nullptr));
    cfg.passive.polarity = int(p.integer_d("polarity", -1, 1, 1));
    if (cfg.passive.polarity == 0) p.fail("polarity", ": 0 is not a polarity (+1 or -1)");
    cfg.passive.offset = p.num_d("offset", "angle", -20, 20, 0);
    // an encoder on the passive joint B1 turns with link 1: it reads phi1 - q1
    cfg.passive.elbow = p.str("measures", {"absolute", "elbow"}, "absolute") == "elbow";
    p.finish();
}

// The stale-measurement check trips when q_i keeps one reading for stale_steps periods while
// |qd_ref_i| > stale_qd_ref_min: that much reference motion must span more than one encoder
// count, or a legitimate slow motion trips it.
void check_stale(Section &ctrl, const bench_config &cfg) {
    const fbc_config &k = cfg.ctrl;
    if (k.stale_steps == 0) return;
    for (int i = 0; i < 2; ++i) {
        double counts = cfg.backend == BENCH_BACKEND_FMU ? cfg.fmu.encoder_counts
                                                          : cfg.cia402.counts_per_rev[i] * cfg.cia402.gear_ratio[i];
        if (!(counts > 0)) continue;  // exact measurement
        double count = 2.0 * M_PI / counts, motion = k.stale_steps * cfg.period * k.stale_qd_ref_min;
        if (motion <= count) {
            char r[320];
            std::snprintf(r, sizeof r, " = %d: %d periods of %g s at stale_qd_ref_min = %g rad/s is "
                          "%.3g rad of motion, not more than one encoder count of joint %d (%.3g rad): a slow "
                          "motion would trip it; raise stale_steps or stale_qd_ref_min (0 = off)",
                          k.stale_steps, k.stale_steps, cfg.period, k.stale_qd_ref_min, motion, i + 1, count);
            ctrl.fail("stale_steps", r);
        }
    }
}

void parse_all(const toml::table &root, const std::string &where, const std::string &base_dir,
               bench_config &cfg) {
    static const std::set<std::string> sections = {"run", "start", "controller", "estimator", "fmu",
                                                  "cia402", "passive_sensor"};
    for (const auto &[k, v] : root) {
        std::string key(k.str());
        if (!sections.count(key))
            throw ConfigError(where + ":" + std::to_string(v.source().begin.line) + ": unknown section [" +
                              key + "] (known: run, start, controller, estimator, fmu, cia402, passive_sensor)");
        if (!v.is_table()) throw ConfigError(where + ": " + key + " must be a table [" + key + "]");
    }
    Section run(root["run"].as_table(), "run", where);
    std::string be = run.str("backend", {"fmu", "cia402"}, nullptr);
    cfg.backend = be == "fmu" ? BENCH_BACKEND_FMU : BENCH_BACKEND_CIA402;
    cfg.timing = run.str("timing", {"realtime", "free"}, "realtime") == "free" ? BENCH_TIMING_FREE
                                                                               : BENCH_TIMING_REALTIME;
    cfg.period = run.num_d("period", "time", 5e-5, 0.1, 1e-3);
    cfg.rt_priority = int(run.integer_d("rt_priority", 1, 99, 80));
    cfg.cpu = int(run.integer_d("cpu", -1, 1023, -1));
    cfg.stats_interval = run.num_d("stats_interval", "time", 1e-2, 3600, 1.0);
    cfg.settle = run.num_d("settle", "time", 0, 60, 0.1);
    cfg.ramp_down = run.num_d("ramp_down", "time", 0, 10, 0.02);
    cfg.log_capacity = int(run.integer_d("log_capacity", 1024, 1 << 24, 1 << 16));
    if (cfg.log_capacity & (cfg.log_capacity - 1))
        run.fail("log_capacity", " = " + std::to_string(cfg.log_capacity) + ": must be a power of two");
    run.finish();

    Section start(root["start"].as_table(), "start", where);
    cfg.start_position_tol = start.num_d("position_tolerance", "angle", 0, 1, 0.01, true);
    cfg.start_assembly_mode = start.mode("assembly_mode");
    start.finish();

    Section ctrl(root["controller"].as_table(), "controller", where);
    if (!root["controller"]) ctrl.fail("variant", ": missing (required), and so is the whole [controller] section");
    parse_controller(ctrl, cfg.ctrl, where);
    Section est(root["estimator"].as_table(), "estimator", where);
    parse_estimator(est, cfg.ctrl, where);

    if (root["fmu"] || cfg.backend == BENCH_BACKEND_FMU) {
        Section fmu(root["fmu"].as_table(), "fmu", where);
        parse_fmu(fmu, cfg.fmu, base_dir);
    }
    const bool cia402 = root["cia402"] || cfg.backend == BENCH_BACKEND_CIA402;
    Section c(root["cia402"].as_table(), "cia402", where);
    const bool refuse_bus = cia402 && parse_cia402(c, cfg.cia402, cfg.period, where);
    // 0x6077 is mapped only in the full layout (TPDO2: velocity + torque)
    if (cia402 && cfg.ctrl.mode.applied_torque && !cfg.cia402.pdo_layout)
        est.fail("applied_torque", " = true: needs the drives' torque actual value 0x6077, which the "
                                   "[cia402] pdo_layout = \"compact\" does not map: set pdo_layout = \"full\"");
    Section passive(root["passive_sensor"].as_table(), "passive_sensor", where);
    parse_passive(est, passive, bool(root["passive_sensor"]), cfg, where);
    if (cia402) check_bus_budget(c, cfg.cia402, cfg.period, refuse_bus, where);
    check_stale(ctrl, cfg);
}

// Plain ASCII text only, before toml++ sees it: Debian's toml++ 3.3.0 reaches
// __builtin_unreachable() on some non-ASCII input (marzer/tomlplusplus#190, #295).
// Any byte >= 0x80, DEL or a control character other than tab, CR, LF is refused.
bool check_ascii(const char *text, size_t n, const char *origin, char *msg, size_t msg_len) {
    unsigned line = 1, col = 1;
    for (size_t i = 0; i < n; ++i, ++col) {
        unsigned char b = static_cast<unsigned char>(text[i]);
        if (b == '\n') {
            ++line;
            col = 0;
        } else if (b >= 0x80 || b == 0x7F || (b < 0x20 && b != '\t' && b != '\r')) {
            std::snprintf(msg, msg_len, "%s:%u: column %u: byte 0x%02X: %s (the config must be plain "
                          "ASCII text)", origin, line, col, b,
                          b >= 0x80 ? "not ASCII" : b == 0 ? "a NUL byte" : "a control character");
            return false;
        }
    }
    return true;
}

}  // namespace

extern "C" int bench_config_parse(const char *text, const char *origin, const char *base_dir,
                                  bench_config *cfg, char *msg, size_t msg_len) {
    std::memset(cfg, 0, sizeof *cfg);
    cfg->ctrl = fbc_config_default();
    std::snprintf(cfg->source, sizeof cfg->source, "%s", origin);
    if (!check_ascii(text, std::strlen(text), origin, msg, msg_len)) return -1;
    try {
        toml::table root = toml::parse(std::string_view(text), std::string_view(origin));
        parse_all(root, origin, base_dir ? base_dir : "", *cfg);
    } catch (const toml::parse_error &e) {
        std::snprintf(msg, msg_len, "%s:%u: TOML syntax: %s", origin, unsigned(e.source().begin.line),
                      std::string(e.description()).c_str());
        return -1;
    } catch (const std::exception &e) {
        std::snprintf(msg, msg_len, "%s", e.what());
        return -1;
    }
    return 0;
}

extern "C" int bench_config_load(const char *path, bench_config *cfg, char *msg, size_t msg_len) {
    std::FILE *f = std::fopen(path, "rb");
    if (!f) {
        std::snprintf(msg, msg_len, "%s: cannot open config: %s", path, std::strerror(errno));
        return -1;
    }
    std::string text;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
    std::fclose(f);
    if (!check_ascii(text.data(), text.size(), path, msg, msg_len)) return -1;  // NUL bytes too
    std::string dir(path);
    size_t slash = dir.find_last_of('/');
    dir = slash == std::string::npos ? "." : dir.substr(0, slash);
    return bench_config_parse(text.c_str(), path, dir.c_str(), cfg, msg, msg_len);
}
