// hydroarm.hpp: a thin header-only C++17 wrapper of the C ABI (hydroarm.h)
// for ros2_control-style hardware interfaces and other C++ controllers.
//
// - hydroarm::Arm owns a handle (RAII, move-only); its methods are the C
//   functions, const, safe to call from several threads at once.
// - Arrays are passed as hydroarm::In / hydroarm::Out views, built
//   implicitly from a pointer and a size ({p, n}), a std::vector<double>,
//   a std::array<double, N> or, in C++20, a std::span<double>.
// - A failing call throws hydroarm::Error, carrying the status code and
//   the library's message.
//
// Real time: the methods that fill an Out (and those returning a struct or
// a std::array) do not allocate on success, as the C functions; the
// overloads that return a std::vector allocate it (for set-up code and
// tests). Throwing allocates: in a loop that must not allocate, call the C
// functions through arm.get() and test their status instead.
#ifndef HYDROARM_HPP
#define HYDROARM_HPP

#include "hydroarm.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>
#if __cplusplus >= 202002L
#include <span>
#endif

namespace hydroarm {

/// A failed call: what() is the library's message, status() its code.
class Error : public std::runtime_error {
public:
    Error(HydroarmStatus status, const std::string &message) : std::runtime_error(message), status_(status) {}
    /// The code, e.g. HYDROARM_DEAD_POINT.
    HydroarmStatus status() const noexcept { return status_; }
    /// The code's name, e.g. "HYDROARM_DEAD_POINT".
    const char *status_name() const noexcept { return hydroarm_status_name(static_cast<int>(status_)); }

private:
    HydroarmStatus status_;
};

/// Throws the calling thread's last error if `status` is not HYDROARM_OK.
inline void check(HydroarmStatus status) {
    if (status != HYDROARM_OK) {
        std::string message(hydroarm_last_error_message(nullptr, 0), '\0');
        hydroarm_last_error_message(&message[0], message.size() + 1);
        throw Error(status, message);
    }
}

/// A read-only array: pointer and number of entries.
struct In {
    const double *data;
    std::size_t size;
    In(const double *p, std::size_t n) noexcept : data(p), size(n) {}
    In(const std::vector<double> &v) noexcept : data(v.data()), size(v.size()) {}
    template <std::size_t N>
    In(const std::array<double, N> &a) noexcept : data(a.data()), size(N) {}
#if __cplusplus >= 202002L
    In(std::span<const double> s) noexcept : data(s.data()), size(s.size()) {}
#endif
};

/// A writable array: pointer and capacity (the result's length is the
/// arm's; see Arm::count).
struct Out {
    double *data;
    std::size_t size;
    Out(double *p, std::size_t n) noexcept : data(p), size(n) {}
    Out(std::vector<double> &v) noexcept : data(v.data()), size(v.size()) {}
    template <std::size_t N>
    Out(std::array<double, N> &a) noexcept : data(a.data()), size(N) {}
#if __cplusplus >= 202002L
    Out(std::span<double> s) noexcept : data(s.data()), size(s.size()) {}
#endif
};

/// Checks at start-up that the loaded library can serve this header (see
/// the ABI policy in hydroarm.h); throws std::runtime_error if not.
inline void check_version() {
    const std::uint32_t lib = hydroarm_version();
    // The same major part, not older than the header, and before 1.0 the
    // same minor part too.
    const bool ok = (lib >> 16) == HYDROARM_VERSION_MAJOR && lib >= HYDROARM_VERSION &&
                    (HYDROARM_VERSION_MAJOR != 0 || ((lib >> 8) & 0xff) == HYDROARM_VERSION_MINOR);
    if (!ok) {
        throw std::runtime_error(std::string("hydroarm: library ") + hydroarm_version_string() +
                                 " does not serve header " + std::to_string(HYDROARM_VERSION_MAJOR) + "." +
                                 std::to_string(HYDROARM_VERSION_MINOR) + "." + std::to_string(HYDROARM_VERSION_PATCH));
    }
}

/// An arm (owns a HydroarmArm handle).
class Arm {
public:
    /// A shipped preset: "my-hoan-2019", "compact-excavator", "patu-655-crane".
    static Arm preset(const std::string &name) { return make(hydroarm_arm_from_preset, name); }
    /// A description file (.toml or .json).
    static Arm load(const std::string &path) { return make(hydroarm_arm_load, path); }
    /// A TOML description.
    static Arm from_toml(const std::string &text) { return make(hydroarm_arm_from_toml, text); }
    /// A JSON description.
    static Arm from_json(const std::string &text) { return make(hydroarm_arm_from_json, text); }

    Arm(Arm &&o) noexcept : h_(std::exchange(o.h_, nullptr)) {}
    Arm &operator=(Arm &&o) noexcept {
        if (this != &o) {
            hydroarm_arm_free(h_);
            h_ = std::exchange(o.h_, nullptr);
        }
        return *this;
    }
    Arm(const Arm &) = delete;
    Arm &operator=(const Arm &) = delete;
    ~Arm() { hydroarm_arm_free(h_); }

    /// The C handle (valid while this Arm lives; NULL after a move).
    const HydroarmArm *get() const noexcept { return h_; }

    /// The number of entries of a kind (HYDROARM_COORDINATES, ...).
    std::size_t count(std::uint32_t kind) const {
        std::size_t c = 0;
        check(hydroarm_arm_count(h_, kind, &c));
        return c;
    }
    /// n, the length of q.
    std::size_t n() const { return count(HYDROARM_COORDINATES); }
    /// K, the number of cylinders.
    std::size_t cylinders() const { return count(HYDROARM_CYLINDERS); }
    /// The name of entry `index` of a kind.
    std::string name(std::uint32_t kind, std::size_t index) const {
        std::size_t len = 0;
        check(hydroarm_arm_name(h_, kind, index, nullptr, 0, &len));
        std::string s(len, '\0');
        check(hydroarm_arm_name(h_, kind, index, &s[0], len + 1, nullptr));
        return s;
    }
    bool slews() const {
        bool s = false;
        check(hydroarm_arm_flags(h_, &s, nullptr));
        return s;
    }
    bool has_hydraulics() const {
        bool h = false;
        check(hydroarm_arm_flags(h_, nullptr, &h));
        return h;
    }
    void limits(Out lower, Out upper) const { check(hydroarm_arm_limits(h_, lower.data, lower.size, upper.data, upper.size)); }

    // ---- real time: fill caller-owned arrays ----------------------------
    /// z from q; returns the 1-based loop number of a dead point, or 0.
    std::size_t closure(In q, Out z) const {
        std::size_t dead = 0;
        check(hydroarm_closure(h_, q.data, q.size, z.data, z.size, &dead));
        return dead;
    }
    std::array<double, 3> tool_position(In q) const {
        std::array<double, 3> e{};
        check(hydroarm_tool_position(h_, q.data, q.size, e.data(), e.size()));
        return e;
    }
    double tool_pitch(In q) const {
        double p = 0.0;
        check(hydroarm_tool_pitch(h_, q.data, q.size, &p));
        return p;
    }
    /// J (3 × n, row-major).
    void tool_jacobian(In q, Out j) const { check(hydroarm_tool_jacobian(h_, q.data, q.size, j.data, j.size)); }
    void inverse_dynamics(In q, In qd, In qdd, Out tau) const {
        check(hydroarm_inverse_dynamics(h_, q.data, q.size, qd.data, qd.size, qdd.data, qdd.size, tau.data, tau.size));
    }
    void forward_dynamics(In q, In qd, In tau, Out qdd) const {
        check(hydroarm_forward_dynamics(h_, q.data, q.size, qd.data, qd.size, tau.data, tau.size, qdd.data, qdd.size));
    }
    /// M̄ (n × n, row-major).
    void mass_matrix(In q, Out m) const { check(hydroarm_mass_matrix(h_, q.data, q.size, m.data, m.size)); }
    void constraint_forces(In q, In qd, In qdd, Out lambda) const {
        check(hydroarm_constraint_forces(h_, q.data, q.size, qd.data, qd.size, qdd.data, qdd.size, lambda.data, lambda.size));
    }
    /// One (x, y, z) row per pin, row-major.
    void pin_forces(In q, In qd, In qdd, Out forces) const {
        check(hydroarm_pin_forces(h_, q.data, q.size, qd.data, qd.size, qdd.data, qdd.size, forces.data, forces.size));
    }
    /// Inverse kinematics near `previous_q`; `pitch` nullptr: none.
    void ik_near(In target, const double *pitch, In previous_q, Out q) const {
        check(hydroarm_ik_near(h_, target.data, target.size, pitch, previous_q.data, previous_q.size, q.data, q.size));
    }
    HydroarmHydraulicForces hydraulic_inverse_dynamics(In q, In qd, In qdd) const {
        HydroarmHydraulicForces f{};
        check(hydroarm_hydraulic_inverse_dynamics(h_, q.data, q.size, qd.data, qd.size, qdd.data, qdd.size, &f));
        return f;
    }
    HydroarmHydraulicLayout hydraulic_layout() const {
        HydroarmHydraulicLayout l{};
        check(hydroarm_hydraulic_layout(h_, &l));
        return l;
    }
    /// The valve-driven state; `p_s` nullptr: the circuit's supply pressure.
    void hydraulic_state(In q, In qd, In p_a, In p_b, const double *p_s, Out y) const {
        check(hydroarm_hydraulic_state(h_, q.data, q.size, qd.data, qd.size, p_a.data, p_a.size, p_b.data, p_b.size, p_s, y.data, y.size));
    }
    /// dy/dt of the valve-driven model; `aux` nullptr: not wanted.
    void hydraulic_rhs(In y, In spool, double slew_torque, bool end_stops, Out dy, HydroarmValveAux *aux = nullptr) const {
        check(hydroarm_hydraulic_rhs(h_, y.data, y.size, spool.data, spool.size, slew_torque, end_stops ? 1 : 0, dy.data, dy.size, aux));
    }

    // ---- conveniences that allocate their result ------------------------
    std::vector<double> closure(In q) const { return fill(count(HYDROARM_DEPENDENT), [&](Out z) { closure(q, z); }); }
    std::vector<double> tool_jacobian(In q) const { return fill(3 * n(), [&](Out j) { tool_jacobian(q, j); }); }
    std::vector<double> inverse_dynamics(In q, In qd, In qdd) const { return fill(n(), [&](Out t) { inverse_dynamics(q, qd, qdd, t); }); }
    std::vector<double> forward_dynamics(In q, In qd, In tau) const { return fill(n(), [&](Out a) { forward_dynamics(q, qd, tau, a); }); }
    std::vector<double> mass_matrix(In q) const { return fill(n() * n(), [&](Out m) { mass_matrix(q, m); }); }
    std::vector<double> constraint_forces(In q, In qd, In qdd) const {
        return fill(count(HYDROARM_DEPENDENT), [&](Out l) { constraint_forces(q, qd, qdd, l); });
    }
    std::vector<double> pin_forces(In q, In qd, In qdd) const {
        return fill(3 * count(HYDROARM_PINS), [&](Out f) { pin_forces(q, qd, qdd, f); });
    }

private:
    explicit Arm(HydroarmArm *h) noexcept : h_(h) {}
    static Arm make(HydroarmStatus (*create)(const char *, HydroarmArm **), const std::string &arg) {
        HydroarmArm *h = nullptr;
        check(create(arg.c_str(), &h));
        return Arm(h);
    }
    template <class F>
    static std::vector<double> fill(std::size_t len, F &&f) {
        std::vector<double> v(len);
        f(Out(v));
        return v;
    }
    HydroarmArm *h_ = nullptr;
};

}  // namespace hydroarm

#endif  // HYDROARM_HPP
