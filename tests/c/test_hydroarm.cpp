// The C++ wrapper's test (run by scripts/check-c, as C++17 and, where the
// compiler has it, C++20 with std::span): the wrapper's results equal the C
// functions' bit for bit (the C test checks those against the core), each
// array form is accepted, failures throw hydroarm::Error with the status
// and the message, and the handle is RAII and move-only.
#include "hydroarm.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <type_traits>

static int failures = 0;
#define CHECK(cond, what)                                                        \
    do {                                                                         \
        if (!(cond)) {                                                           \
            failures++;                                                          \
            std::fprintf(stderr, "FAIL %s:%d: %s\n", __FILE__, __LINE__, what);  \
        }                                                                        \
    } while (0)

static bool same(const double *a, const double *b, std::size_t n) { return std::memcmp(a, b, n * sizeof(double)) == 0; }

static_assert(!std::is_copy_constructible<hydroarm::Arm>::value, "move-only");
static_assert(std::is_nothrow_move_constructible<hydroarm::Arm>::value, "noexcept move");

int main() {
    hydroarm::check_version();
    hydroarm::Arm arm = hydroarm::Arm::preset("compact-excavator");
    const std::size_t n = arm.n();
    CHECK(n == 4 && arm.cylinders() == 3 && arm.slews() && arm.has_hydraulics(), "sizes and flags");
    CHECK(arm.name(HYDROARM_CYLINDERS, 2) == "bucket_cylinder", "name");

    // A state at mid-travel, small rates.
    std::vector<double> lo(n), hi(n), q(n), qd(n, 0.02), qdd(n, 0.1);
    arm.limits(lo, hi);
    for (std::size_t i = 0; i < n; i++) {
        q[i] = std::isfinite(lo[i]) && std::isfinite(hi[i]) ? 0.5 * (lo[i] + hi[i]) : 0.3;
    }

    // The C function's result ...
    double tau_c[HYDROARM_MAX_COORDS];
    CHECK(hydroarm_inverse_dynamics(arm.get(), q.data(), n, qd.data(), n, qdd.data(), n, tau_c, n) == HYDROARM_OK, "C call");
    // ... and the wrapper's, through every array form.
    std::array<double, 4> qa{}, qda{}, qdda{}, tau_a{};
    std::copy(q.begin(), q.end(), qa.begin());
    std::copy(qd.begin(), qd.end(), qda.begin());
    std::copy(qdd.begin(), qdd.end(), qdda.begin());
    arm.inverse_dynamics(qa, qda, qdda, tau_a);
    CHECK(same(tau_a.data(), tau_c, n), "std::array");
    std::vector<double> tau_v = arm.inverse_dynamics(q, qd, qdd);
    CHECK(tau_v.size() == n && same(tau_v.data(), tau_c, n), "std::vector");
    double tau_p[HYDROARM_MAX_COORDS];
    arm.inverse_dynamics({q.data(), n}, {qd.data(), n}, {qdd.data(), n}, {tau_p, HYDROARM_MAX_COORDS});
    CHECK(same(tau_p, tau_c, n), "pointer + size");
#if __cplusplus >= 202002L
    std::span<const double> qs(q);
    std::array<double, 4> tau_s{};
    arm.inverse_dynamics(qs, std::span<const double>(qd), std::span<const double>(qdd), std::span<double>(tau_s));
    CHECK(same(tau_s.data(), tau_c, n), "std::span");
#endif

    // Forward dynamics undoes it; the other calls agree with the C ones.
    std::vector<double> back = arm.forward_dynamics(q, qd, tau_v);
    double back_c[HYDROARM_MAX_COORDS];
    CHECK(hydroarm_forward_dynamics(arm.get(), q.data(), n, qd.data(), n, tau_c, n, back_c, n) == HYDROARM_OK, "C fd");
    CHECK(same(back.data(), back_c, n), "forward dynamics");
    for (std::size_t i = 0; i < n; i++) {
        CHECK(std::fabs(back[i] - qdd[i]) < 1e-8, "forward dynamics undoes inverse dynamics");
    }
    std::vector<double> z = arm.closure(q), jac = arm.tool_jacobian(q), m = arm.mass_matrix(q);
    std::vector<double> lam = arm.constraint_forces(q, qd, qdd), pins = arm.pin_forces(q, qd, qdd);
    std::vector<double> z_c(z.size()), jac_c(jac.size()), m_c(m.size()), lam_c(lam.size()), pins_c(pins.size());
    CHECK(hydroarm_closure(arm.get(), q.data(), n, z_c.data(), z_c.size(), nullptr) == HYDROARM_OK && same(z.data(), z_c.data(), z.size()), "closure");
    CHECK(hydroarm_tool_jacobian(arm.get(), q.data(), n, jac_c.data(), jac_c.size()) == HYDROARM_OK && same(jac.data(), jac_c.data(), jac.size()), "jacobian");
    CHECK(hydroarm_mass_matrix(arm.get(), q.data(), n, m_c.data(), m_c.size()) == HYDROARM_OK && same(m.data(), m_c.data(), m.size()), "mass matrix");
    CHECK(hydroarm_constraint_forces(arm.get(), q.data(), n, qd.data(), n, qdd.data(), n, lam_c.data(), lam_c.size()) == HYDROARM_OK &&
              same(lam.data(), lam_c.data(), lam.size()), "constraint forces");
    CHECK(hydroarm_pin_forces(arm.get(), q.data(), n, qd.data(), n, qdd.data(), n, pins_c.data(), pins_c.size()) == HYDROARM_OK &&
              same(pins.data(), pins_c.data(), pins.size()), "pin forces");
    std::array<double, 3> e = arm.tool_position(q);
    double e_c[3];
    CHECK(hydroarm_tool_position(arm.get(), q.data(), n, e_c, 3) == HYDROARM_OK && same(e.data(), e_c, 3), "tool position");
    double pitch = arm.tool_pitch(q);
    std::vector<double> q_ik(n);
    arm.ik_near(e, &pitch, q, q_ik);
    for (std::size_t i = 0; i < n; i++) {
        CHECK(std::fabs(q_ik[i] - q[i]) < 1e-9, "ik_near finds the state again");
    }

    // Hydraulics.
    HydroarmHydraulicForces h = arm.hydraulic_inverse_dynamics(q, qd, qdd);
    HydroarmHydraulicForces h_c;
    CHECK(hydroarm_hydraulic_inverse_dynamics(arm.get(), q.data(), n, qd.data(), n, qdd.data(), n, &h_c) == HYDROARM_OK, "C hid");
    CHECK(h.cylinders == 3 && same(h.p_a, h_c.p_a, 3) && same(h.p_b, h_c.p_b, 3) && same(h.q_a, h_c.q_a, 3), "hydraulic inverse dynamics");
    HydroarmHydraulicLayout l = arm.hydraulic_layout();
    std::vector<double> y(l.len), dy(l.len), dy_c(l.len);
    std::vector<double> pa(h.p_a, h.p_a + 3), pb(h.p_b, h.p_b + 3);
    for (double &p : pa) p += 1e5;
    for (double &p : pb) p += 1e5;
    arm.hydraulic_state(q, qd, pa, pb, nullptr, y);
    std::array<double, 3> spool{0.3, -0.2, 0.5};
    HydroarmValveAux aux;
    arm.hydraulic_rhs(y, spool, 100.0, true, dy, &aux);
    CHECK(hydroarm_hydraulic_rhs(arm.get(), y.data(), l.len, spool.data(), 3, 100.0, 1, dy_c.data(), l.len, nullptr) == HYDROARM_OK &&
              same(dy.data(), dy_c.data(), l.len), "valve-driven rhs");

    // Failures throw, with the status and the library's message.
    std::vector<double> q_short(q.begin(), q.end() - 1);
    try {
        arm.inverse_dynamics(q_short, qd, qdd);
        CHECK(false, "a short q throws");
    } catch (const hydroarm::Error &err) {
        CHECK(err.status() == HYDROARM_WRONG_LENGTH, "status of a short q");
        CHECK(std::string(err.what()) == "input q has 3 entries; this arm needs 4", err.what());
        CHECK(std::string(err.status_name()) == "HYDROARM_WRONG_LENGTH", "status name");
    }
    try {
        std::array<double, 2> small{};
        arm.inverse_dynamics(q, qd, qdd, small);
        CHECK(false, "a short output throws");
    } catch (const hydroarm::Error &err) {
        CHECK(err.status() == HYDROARM_BUFFER_TOO_SMALL, "status of a short output");
        CHECK(std::string(err.what()) == "hydroarm_inverse_dynamics: output tau has 2 entries; the result needs 4", err.what());
    }
    try {
        hydroarm::Arm::preset("no-such-arm");
        CHECK(false, "an unknown preset throws");
    } catch (const hydroarm::Error &err) {
        CHECK(err.status() == HYDROARM_UNKNOWN_NAME, "status of an unknown preset");
        CHECK(std::string(err.what()).find("compact-excavator") != std::string::npos, err.what());
    }

    // RAII: a moved-from arm holds nothing, and throws HYDROARM_NULL_POINTER.
    hydroarm::Arm moved = std::move(arm);
    CHECK(arm.get() == nullptr && moved.get() != nullptr, "move");
    try {
        (void)arm.n();
        CHECK(false, "a moved-from arm throws");
    } catch (const hydroarm::Error &err) {
        CHECK(err.status() == HYDROARM_NULL_POINTER, "status of a moved-from arm");
    }
    moved = hydroarm::Arm::preset("my-hoan-2019");
    CHECK(moved.n() == 3, "move assignment");

    if (failures) {
        std::fprintf(stderr, "test_hydroarm_cpp (C++%ld): %d FAILED\n", __cplusplus / 100 % 100, failures);
        return 1;
    }
    std::printf("test_hydroarm_cpp (C++%ld): ok\n", __cplusplus / 100 % 100);
    return 0;
}
