// paper.cpp: the C++ version of paper.c, with an RAII wrapper around the C API.
//
//     paper_cpp INPUTS.csv PARAMS.txt [T_END]
//
// Reads the IMU/log samples (the paper's first 600 s, written by the core's simulator) and the
// parameters ("name value" lines, dotted names, SI units), runs the filter over the rows with
// time < T_END (default 600 s), saving and restoring its state halfway, and prints the final
// solution as "name value" lines.
//
// Build (static):
//     c++ -std=c++17 -I capi/include paper.cpp target/release/libemlog_ins.a -lpthread -ldl -lm
#include "emlog_ins.h"

#include <array>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace emlog {

// Throws std::runtime_error for a failed status, with the library's messages.
inline void check(EmLogInsStatus status, const char *what, const EmLogIns *ins = nullptr) {
    if (status == EMLOG_INS_OK) {
        return;
    }
    std::string msg = std::string(what) + ": " + emlog_ins_status_message(status);
    if (ins != nullptr) {
        msg += std::string(" (") + emlog_ins_last_error(ins) + ")";
    }
    throw std::runtime_error(msg);
}

// A configuration with the paper's defaults, settable by parameter name.
class Config {
  public:
    Config() : cfg_(emlog_ins_config_default()) {}
    void set(const std::string &name, double value) {
        check(emlog_ins_config_set(&cfg_, name.c_str(), value), name.c_str());
    }
    const EmLogInsConfig &c() const { return cfg_; }

  private:
    EmLogInsConfig cfg_;
};

// Owns one filter handle: non-copyable, movable; a moved-from Ins holds no filter.
class Ins {
  public:
    explicit Ins(const Config &cfg) {
        EmLogInsStatus st = emlog_ins_new(&cfg.c(), &ins_);
        if (st != EMLOG_INS_OK) {
            char why[256];
            emlog_ins_config_validate(&cfg.c(), why, sizeof why);
            throw std::runtime_error(std::string("emlog_ins_new: ") +
                                     emlog_ins_status_message(st) + " (" + why + ")");
        }
    }
    ~Ins() { emlog_ins_free(ins_); }
    Ins(const Ins &) = delete;
    Ins &operator=(const Ins &) = delete;
    Ins(Ins &&other) noexcept : ins_(std::exchange(other.ins_, nullptr)) {}
    Ins &operator=(Ins &&other) noexcept {
        if (this != &other) {
            emlog_ins_free(ins_);
            ins_ = std::exchange(other.ins_, nullptr);
        }
        return *this;
    }

    // One sample held over dt [s]: gyro [rad/s] and accel [m/s^2] in body axes, log speed
    // through water [m/s].
    void step(double dt, const std::array<double, 3> &gyro, const std::array<double, 3> &accel,
              double log_speed, bool log_valid) {
        check(emlog_ins_step(ins_, dt, gyro.data(), accel.data(), log_speed, log_valid),
              "emlog_ins_step", ins_);
    }

    EmLogInsSolution solution() const {
        EmLogInsSolution s{};
        s.struct_size = static_cast<std::uint32_t>(sizeof s);
        check(emlog_ins_solution(ins_, &s), "emlog_ins_solution", ins_);
        return s;
    }

    std::vector<std::uint8_t> save() const {
        std::size_t size = 0;
        check(emlog_ins_state_size(ins_, &size), "emlog_ins_state_size", ins_);
        std::vector<std::uint8_t> buf(size);
        std::size_t written = 0;
        check(emlog_ins_save_state(ins_, buf.data(), buf.size(), &written),
              "emlog_ins_save_state", ins_);
        buf.resize(written);
        return buf;
    }

    void load(const std::vector<std::uint8_t> &state) {
        check(emlog_ins_load_state(ins_, state.data(), state.size()), "emlog_ins_load_state",
              ins_);
    }

  private:
    EmLogIns *ins_ = nullptr;
};

}  // namespace emlog

namespace {

// The columns the example uses, in the order of v below (others are ignored).
const std::array<const char *, 10> kColumns = {
    "time",        "dt",          "imu.gyro_x",  "imu.gyro_y", "imu.gyro_z",
    "imu.accel_x", "imu.accel_y", "imu.accel_z", "log.speed",  "log.valid"};

std::string strip_eol(std::string s) {
    while (!s.empty() && (s.back() == '\r' || s.back() == '\n')) {
        s.pop_back();
    }
    return s;
}

// Parses a number with strtod (exactly as the C example does).
double number(const std::string &text, const std::string &where) {
    char *end = nullptr;
    double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size()) {
        throw std::runtime_error(where + ": not a number: \"" + text + "\"");
    }
    return v;
}

emlog::Config read_params(const std::string &path) {
    std::ifstream in(path);
    if (!in) {
        throw std::runtime_error("cannot open " + path);
    }
    emlog::Config cfg;
    std::string line;
    int lineno = 0;
    while (std::getline(in, line)) {
        ++lineno;
        line = line.substr(0, line.find('#'));
        for (char &c : line) {
            if (c == '=') {
                c = ' ';
            }
        }
        std::istringstream fields(line);
        std::string name;
        std::string text;
        if (!(fields >> name)) {
            continue;
        }
        const std::string where = path + ":" + std::to_string(lineno);
        if (!(fields >> text)) {
            throw std::runtime_error(where + ": expected \"name value\"");
        }
        cfg.set(name, number(text, where));
    }
    return cfg;
}

void print_solution(const EmLogInsSolution &s) {
    auto real = [](const char *name, double v) { std::printf("%s %.17g\n", name, v); };
    auto count = [](const char *name, std::uint64_t v) {
        std::printf("%s %" PRIu64 "\n", name, v);
    };
    real("time", s.time);
    real("nav.latitude", s.nav.latitude);
    real("nav.longitude", s.nav.longitude);
    real("nav.height", s.nav.height);
    real("nav.v_north", s.nav.v_north);
    real("nav.v_east", s.nav.v_east);
    real("nav.v_down", s.nav.v_down);
    real("nav.roll", s.nav.roll);
    real("nav.pitch", s.nav.pitch);
    real("nav.heading", s.nav.heading);
    real("nav.q0", s.nav.q[0]);
    real("nav.q1", s.nav.q[1]);
    real("nav.q2", s.nav.q[2]);
    real("nav.q3", s.nav.q[3]);
    real("est.accel_bias_x", s.est.accel_bias_x);
    real("est.accel_bias_y", s.est.accel_bias_y);
    real("est.gyro_bias_x", s.est.gyro_bias_x);
    real("est.gyro_bias_y", s.est.gyro_bias_y);
    real("est.gyro_bias_z", s.est.gyro_bias_z);
    real("est.log_scale_factor", s.est.log_scale_factor);
    real("est.log_bias", s.est.log_bias);
    real("est.current_north", s.est.current_north);
    real("est.current_east", s.est.current_east);
    real("sigma.v_north", s.sigma.v_north);
    real("sigma.v_east", s.sigma.v_east);
    real("sigma.roll", s.sigma.roll);
    real("sigma.pitch", s.sigma.pitch);
    real("sigma.heading", s.sigma.heading);
    real("sigma.accel_bias_x", s.sigma.accel_bias_x);
    real("sigma.accel_bias_y", s.sigma.accel_bias_y);
    real("sigma.gyro_bias_x", s.sigma.gyro_bias_x);
    real("sigma.gyro_bias_y", s.sigma.gyro_bias_y);
    real("sigma.gyro_bias_z", s.sigma.gyro_bias_z);
    real("sigma.log_scale_factor", s.sigma.log_scale_factor);
    real("sigma.log_bias", s.sigma.log_bias);
    real("sigma.current_north", s.sigma.current_north);
    real("sigma.current_east", s.sigma.current_east);
    real("sigma.position_north", s.sigma.position_north);
    real("sigma.position_east", s.sigma.position_east);
    real("sigma.position_horizontal", s.sigma.position_horizontal);
    count("kf.updates", s.kf.updates);
    count("kf.rejected", s.kf.rejected);
    count("kf.consecutive_rejections", s.kf.consecutive_rejections);
    count("kf.repairs", s.kf.repairs);
    std::printf("kf.status %d\n", static_cast<int>(s.kf.status));
    real("kf.innovation_north", s.kf.innovation_north);
    real("kf.innovation_east", s.kf.innovation_east);
    real("kf.nis", s.kf.nis);
    count("kf.fix_updates", s.kf.fix_updates);
    count("kf.fix_rejected", s.kf.fix_rejected);
    count("kf.bad_inputs", s.kf.bad_inputs);
    count("kf.heading_hypotheses", s.kf.heading_hypotheses);
    std::printf("kf.aligned %d\n", s.kf.aligned ? 1 : 0);
}

int run(int argc, char **argv) {
    if (argc < 3 || argc > 4) {
        std::cerr << "usage: " << argv[0] << " INPUTS.csv PARAMS.txt [T_END]\n";
        return 2;
    }
    const double t_end = argc == 4 ? number(argv[3], "T_END") : 600.0;
    emlog::check(EMLOG_INS_CHECK_ABI(), "header and library do not match");

    emlog::Ins ins(read_params(argv[2]));

    // A sample beyond imu.max_gyro is refused (an exception) and leaves the filter unchanged.
    try {
        ins.step(0.02, {0.0, 0.0, 1e9}, {0.0, 0.0, 0.0}, 0.0, false);
        throw std::logic_error("an implausible sample was not refused");
    } catch (const std::runtime_error &) {
    }

    const std::string path = argv[1];
    std::ifstream csv(path);
    if (!csv) {
        throw std::runtime_error("cannot open " + path);
    }
    std::string line;
    if (!std::getline(csv, line)) {
        throw std::runtime_error(path + ": no header");
    }
    // The header position of each of kColumns.
    std::vector<std::string> header;
    {
        std::istringstream names(strip_eol(line));
        std::string name;
        while (std::getline(names, name, ',')) {
            header.push_back(name);
        }
    }
    std::array<std::size_t, 10> at{};
    for (std::size_t k = 0; k < kColumns.size(); ++k) {
        std::size_t i = 0;
        while (i < header.size() && header[i] != kColumns[k]) {
            ++i;
        }
        if (i == header.size()) {
            throw std::runtime_error(path + ": the header has no column " + kColumns[k]);
        }
        at[k] = i;
    }
    bool checkpointed = false;
    long row = 0;
    while (std::getline(csv, line)) {
        ++row;
        const std::string where = path + ": row " + std::to_string(row);
        std::istringstream fields(strip_eol(line));
        std::vector<double> all;
        std::string text;
        while (std::getline(fields, text, ',')) {
            all.push_back(number(text, where));
        }
        if (all.size() != header.size()) {
            throw std::runtime_error(where + ": expected " + std::to_string(header.size()) +
                                     " numbers");
        }
        std::array<double, 10> v{};
        for (std::size_t k = 0; k < v.size(); ++k) {
            v[k] = all[at[k]];
        }
        if (v[0] >= t_end) {
            break;
        }
        if (!checkpointed && v[0] >= 0.5 * t_end) {
            // Save, destroy, restore into a fresh filter (moved in by assignment).
            checkpointed = true;
            const std::vector<std::uint8_t> state = ins.save();
            ins = emlog::Ins(emlog::Config());
            ins.load(state);
        }
        ins.step(v[1], {v[2], v[3], v[4]}, {v[5], v[6], v[7]}, v[8], v[9] != 0.0);
    }
    print_solution(ins.solution());
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    try {
        return run(argc, argv);
    } catch (const std::exception &e) {
        std::cerr << "paper_cpp: " << e.what() << "\n";
        return 1;
    }
}
