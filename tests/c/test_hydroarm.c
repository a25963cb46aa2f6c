/*
 * The C test of the C ABI (run by scripts/check-c): every function's
 * results for the reference states of every preset, compared bit for bit
 * with the core's own results for the same inputs (hydroarm_reference.h,
 * written by crates/hydroarm-c/examples/c_reference.rs, which calls the
 * core directly); every error path's code and message (the core's message
 * word for word where the core finds the error); one handle shared by
 * several threads.
 *
 * Usage: test_hydroarm PRESET_FILE   (the compact excavator's .toml)
 */
#include "hydroarm.h"
#include "hydroarm_reference.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;
static size_t compared = 0;

#define CHECK(cond, ...)                                                  \
    do {                                                                  \
        if (!(cond)) {                                                    \
            failures++;                                                   \
            fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);          \
            fprintf(stderr, __VA_ARGS__);                                 \
            fputc('\n', stderr);                                          \
        }                                                                 \
    } while (0)

static const char *message(void) {
    static char buf[HYDROARM_MESSAGE_CAPACITY + 1];
    size_t len = hydroarm_last_error_message(buf, sizeof buf);
    CHECK(len == strlen(buf), "message length %zu vs %zu", len, strlen(buf));
    return buf;
}

/* A call that must succeed. */
#define OK(call)                                                                     \
    do {                                                                             \
        HydroarmStatus st_ = (call);                                                 \
        CHECK(st_ == HYDROARM_OK, "%s -> %s: %s", #call, hydroarm_status_name(st_), message()); \
    } while (0)

/* Bit-for-bit equality of n doubles (memcmp: -0.0 and 0.0 differ). */
static void same(const char *what, const char *preset, const double *got, const double *want, size_t n) {
    for (size_t i = 0; i < n; i++) {
        compared++;
        if (memcmp(&got[i], &want[i], sizeof(double)) != 0) {
            CHECK(0, "%s %s[%zu]: C ABI %.17g, core %.17g", preset, what, i, got[i], want[i]);
            return;
        }
    }
}

/* A call that must fail with `code` and the message `msg`. */
static void fails(const char *call, HydroarmStatus st, HydroarmStatus code, const char *msg) {
    CHECK(st == code, "%s -> %s, expected %s", call, hydroarm_status_name(st), hydroarm_status_name(code));
    CHECK(hydroarm_last_error_status() == code, "%s: last status %s", call, hydroarm_status_name(hydroarm_last_error_status()));
    const char *got = message();
    CHECK(strcmp(got, msg) == 0, "%s: message\n  got:      %s\n  expected: %s", call, got, msg);
}
#define FAILS(call, code, msg) fails(#call, (call), (code), (msg))

static void check_case(const RefCase *c) {
    HydroarmArm *arm = NULL;
    OK(hydroarm_arm_from_preset(c->preset, &arm));
    if (arm == NULL) {
        return;
    }
    const char *p = c->preset;
    size_t n = c->n, count = 0;
    OK(hydroarm_arm_count(arm, HYDROARM_COORDINATES, &count));
    CHECK(count == n, "%s n %zu vs %zu", p, count, n);
    OK(hydroarm_arm_count(arm, HYDROARM_CYLINDERS, &count));
    CHECK(count == c->k, "%s k %zu vs %zu", p, count, c->k);
    OK(hydroarm_arm_count(arm, HYDROARM_DEPENDENT, &count));
    CHECK(count == c->nz, "%s nz %zu vs %zu", p, count, c->nz);
    OK(hydroarm_arm_count(arm, HYDROARM_PINS, &count));
    CHECK(count == c->npins, "%s pins %zu vs %zu", p, count, c->npins);
    char name[64];
    size_t name_len = 0;
    for (size_t i = 0; i < n; i++) {
        OK(hydroarm_arm_name(arm, HYDROARM_COORDINATES, i, name, sizeof name, &name_len));
        CHECK(strcmp(name, c->coordinate_names[i]) == 0 && name_len == strlen(name), "%s coordinate %zu: %s vs %s", p, i, name, c->coordinate_names[i]);
    }
    for (size_t i = 0; i < c->npins; i++) {
        OK(hydroarm_arm_name(arm, HYDROARM_PINS, i, name, sizeof name, NULL));
        CHECK(strcmp(name, c->pin_names[i]) == 0, "%s pin %zu: %s vs %s", p, i, name, c->pin_names[i]);
    }
    bool slews = false, hyd = false;
    OK(hydroarm_arm_flags(arm, &slews, &hyd));
    CHECK(slews == (c->slews != 0) && hyd == (c->has_hydraulics != 0), "%s flags", p);
    double lo[HYDROARM_MAX_COORDS], hi[HYDROARM_MAX_COORDS];
    OK(hydroarm_arm_limits(arm, lo, HYDROARM_MAX_COORDS, hi, HYDROARM_MAX_COORDS));
    same("lower", p, lo, c->lower, n);
    same("upper", p, hi, c->upper, n);

    double z[REF_MAX_DEPENDENT], e[3], pitch, jac[3 * HYDROARM_MAX_COORDS], tau[HYDROARM_MAX_COORDS];
    double qdd[HYDROARM_MAX_COORDS], mass[HYDROARM_MAX_COORDS * HYDROARM_MAX_COORDS];
    double lambda[REF_MAX_DEPENDENT], pins[3 * 4 * HYDROARM_MAX_LINKS];
    size_t dead = 99;
    OK(hydroarm_closure(arm, c->q, n, z, c->nz, &dead));
    same("z", p, z, c->z, c->nz);
    CHECK(dead == c->dead_point, "%s dead point %zu vs %zu", p, dead, c->dead_point);
    OK(hydroarm_tool_position(arm, c->q, n, e, 3));
    same("tool position", p, e, c->e, 3);
    OK(hydroarm_tool_pitch(arm, c->q, n, &pitch));
    same("tool pitch", p, &pitch, &c->pitch, 1);
    OK(hydroarm_tool_jacobian(arm, c->q, n, jac, 3 * n));
    same("jacobian", p, jac, c->jac, 3 * n);
    OK(hydroarm_inverse_dynamics(arm, c->q, n, c->qd, n, c->qdd, n, tau, n));
    same("tau", p, tau, c->tau, n);
    OK(hydroarm_forward_dynamics(arm, c->q, n, c->qd, n, c->tau_fd, n, qdd, HYDROARM_MAX_COORDS));
    same("qdd (forward dynamics)", p, qdd, c->qdd_fd, n);
    OK(hydroarm_mass_matrix(arm, c->q, n, mass, n * n));
    same("mass matrix", p, mass, c->mass, n * n);
    OK(hydroarm_constraint_forces(arm, c->q, n, c->qd, n, c->qdd, n, lambda, c->nz));
    same("lambda", p, lambda, c->lambda, c->nz);
    OK(hydroarm_pin_forces(arm, c->q, n, c->qd, n, c->qdd, n, pins, 3 * c->npins));
    same("pin forces", p, pins, c->pins, 3 * c->npins);

    /* An output that is an input: results are written after the inputs are read. */
    double alias[HYDROARM_MAX_COORDS];
    memcpy(alias, c->qdd, n * sizeof(double));
    OK(hydroarm_inverse_dynamics(arm, c->q, n, c->qd, n, alias, n, alias, n));
    same("tau (output = qdd)", p, alias, c->tau, n);

    if (c->has_ik) {
        double q[HYDROARM_MAX_COORDS];
        OK(hydroarm_ik_near(arm, c->ik_target, 3, c->ik_has_pitch ? &c->ik_pitch : NULL, c->q, n, q, n));
        same("ik_near", p, q, c->ik_q, n);
    }

    HydroarmHydraulicForces h;
    OK(hydroarm_hydraulic_inverse_dynamics(arm, c->q, n, c->qd, n, c->qdd, n, &h));
    CHECK(h.cylinders == c->k, "%s cylinders", p);
    same("hid slew torque", p, &h.slew_torque, &c->hid_slew_torque, 1);
    same("hid rigid", p, h.rigid, c->hid_rigid, c->k);
    same("hid friction", p, h.friction, c->hid_friction, c->k);
    same("hid force", p, h.force, c->hid_force, c->k);
    same("hid p_a", p, h.p_a, c->hid_p_a, c->k);
    same("hid p_b", p, h.p_b, c->hid_p_b, c->k);
    same("hid q_a", p, h.q_a, c->hid_q_a, c->k);
    same("hid q_b", p, h.q_b, c->hid_q_b, c->k);
    same("hid power", p, h.power, c->hid_power, c->k);
    same("hid total power", p, &h.total_power, &c->hid_total_power, 1);
    same("hid pump flow", p, &h.pump_flow, &c->hid_pump_flow, 1);
    same("hid pump pressure", p, &h.pump_pressure, &c->hid_pump_pressure, 1);
    same("hid pump power", p, &h.pump_power, &c->hid_pump_power, 1);
    CHECK(h.over_relief == c->hid_over_relief, "%s over relief %d vs %d", p, h.over_relief, c->hid_over_relief);
    same("hid over-relief pressure", p, &h.over_relief_pressure, &c->hid_over_relief_pressure, 1);

    HydroarmHydraulicLayout l;
    OK(hydroarm_hydraulic_layout(arm, &l));
    size_t lay[7] = {l.n, l.k, l.pa, l.pb, l.ps, l.e, l.len};
    CHECK(memcmp(lay, c->layout, sizeof lay) == 0, "%s layout", p);
    double y[REF_HCAP], dy[REF_HCAP];
    OK(hydroarm_hydraulic_state(arm, c->q, n, c->qd, n, c->p_a, c->k, c->p_b, c->k, NULL, y, l.len));
    same("valve-driven state", p, y, c->y, l.len);
    HydroarmValveAux a;
    OK(hydroarm_hydraulic_rhs(arm, c->y, l.len, c->spool, c->k, c->slew_torque, 1, dy, l.len, &a));
    same("valve-driven rhs", p, dy, c->dy, l.len);
    same("aux q_a", p, a.q_a, c->aux_q_a, HYDROARM_MAX_LINKS);
    same("aux q_b", p, a.q_b, c->aux_q_b, HYDROARM_MAX_LINKS);
    same("aux q_relief_a", p, a.q_relief_a, c->aux_q_relief_a, HYDROARM_MAX_LINKS);
    same("aux q_relief_b", p, a.q_relief_b, c->aux_q_relief_b, HYDROARM_MAX_LINKS);
    same("aux force", p, a.force, c->aux_force, HYDROARM_MAX_LINKS);
    same("aux friction", p, a.friction, c->aux_friction, HYDROARM_MAX_LINKS);
    same("aux end stop", p, a.end_stop, c->aux_end_stop, HYDROARM_MAX_LINKS);
    same("aux power", p, a.power, c->aux_power, HYDROARM_MAX_LINKS);
    same("aux spool", p, a.spool, c->aux_spool, HYDROARM_MAX_LINKS);
    same("aux pump flow", p, &a.pump_flow, &c->aux_pump_flow, 1);
    same("aux supply pressure", p, &a.p_supply, &c->aux_p_supply, 1);
    /* aux is optional. */
    OK(hydroarm_hydraulic_rhs(arm, c->y, l.len, c->spool, c->k, c->slew_torque, 1, dy, l.len, NULL));
    same("valve-driven rhs (no aux)", p, dy, c->dy, l.len);
    hydroarm_arm_free(arm);
}

/* The first reference case of the compact excavator. */
static const RefCase *excavator(void) {
    for (size_t i = 0; i < REF_NCASES; i++) {
        if (strcmp(REF_CASES[i].preset, "compact-excavator") == 0) {
            return &REF_CASES[i];
        }
    }
    CHECK(0, "no compact-excavator case");
    exit(1);
}

/* The same arm from a file, its TOML text and its JSON text: the same numbers. */
static void check_sources(const char *path) {
    const RefCase *c = excavator();
    FILE *f = fopen(path, "rb");
    CHECK(f != NULL, "cannot open %s", path);
    if (f == NULL) {
        return;
    }
    static char text[1 << 16];
    size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = '\0';
    HydroarmArm *arms[3] = {NULL, NULL, NULL};
    OK(hydroarm_arm_load(path, &arms[0]));
    OK(hydroarm_arm_from_toml(text, &arms[1]));
    OK(hydroarm_arm_from_json(EXCAVATOR_JSON, &arms[2]));
    const char *what[3] = {"from file", "from TOML text", "from JSON text"};
    for (int i = 0; i < 3; i++) {
        double tau[HYDROARM_MAX_COORDS];
        if (arms[i] == NULL) {
            continue;
        }
        OK(hydroarm_inverse_dynamics(arms[i], c->q, c->n, c->qd, c->n, c->qdd, c->n, tau, c->n));
        same(what[i], c->preset, tau, c->tau, c->n);
        hydroarm_arm_free(arms[i]);
    }
}

static void check_errors(void) {
    const RefCase *c = excavator();
    char expected[256];
    HydroarmArm *arm = NULL;
    OK(hydroarm_arm_from_preset("compact-excavator", &arm));
    if (arm == NULL) {
        return;
    }
    const size_t n = 4;
    double tau[HYDROARM_MAX_COORDS], z[REF_MAX_DEPENDENT], q[HYDROARM_MAX_COORDS];

    /* The core's errors: its messages, word for word. */
    FAILS(hydroarm_inverse_dynamics(arm, ERR_Q, n - 1, ERR_QD, n, ERR_QDD, n, tau, n), HYDROARM_WRONG_LENGTH, MSG_WRONG_LENGTH);
    double qd_nan[4];
    memcpy(qd_nan, ERR_QD, sizeof qd_nan);
    qd_nan[1] = NAN;
    FAILS(hydroarm_inverse_dynamics(arm, ERR_Q, n, qd_nan, n, ERR_QDD, n, tau, n), HYDROARM_INVALID_ARGUMENT, MSG_NON_FINITE);
    FAILS(hydroarm_inverse_dynamics(arm, ERR_Q_FAR, n, ERR_QD, n, ERR_QDD, n, tau, n), HYDROARM_OUT_OF_ASSEMBLY, MSG_OUT_OF_ASSEMBLY);
    FAILS(hydroarm_inverse_dynamics(arm, ERR_Q_DEAD, n, ERR_QD, n, ERR_QDD, n, tau, n), HYDROARM_DEAD_POINT, MSG_DEAD_POINT);
    size_t dead = 0;
    OK(hydroarm_closure(arm, ERR_Q_DEAD, n, z, REF_MAX_DEPENDENT, &dead));
    CHECK(dead == ERR_DEAD_LOOP, "closure at the dead point flags loop %zu, expected %zu", dead, ERR_DEAD_LOOP);
    FAILS(hydroarm_ik_near(arm, ERR_FAR_TARGET, 3, &ERR_FAR_PITCH, ERR_Q, n, q, n), HYDROARM_UNREACHABLE, MSG_UNREACHABLE);
    HydroarmArm *other = (HydroarmArm *)1;
    FAILS(hydroarm_arm_from_preset("no-such-arm", &other), HYDROARM_UNKNOWN_NAME, MSG_UNKNOWN_PRESET);
    CHECK(other == NULL, "a failed creation leaves NULL");
    FAILS(hydroarm_arm_load("no-such-dir/arm.toml", &other), HYDROARM_FILE_ERROR, MSG_MISSING_FILE);
    FAILS(hydroarm_arm_from_toml("this is not = = toml", &other), HYDROARM_FILE_ERROR, MSG_BAD_TOML);
    HydroarmArm *plain = NULL;
    OK(hydroarm_arm_from_toml(EXCAVATOR_NO_HYDRAULICS_TOML, &plain));
    HydroarmHydraulicForces h;
    FAILS(hydroarm_hydraulic_inverse_dynamics(plain, ERR_Q, n, ERR_QD, n, ERR_QDD, n, &h), HYDROARM_INVALID_OPTION, MSG_NO_HYDRAULICS);
    hydroarm_arm_free(plain);

    /* The boundary's own errors. */
    FAILS(hydroarm_inverse_dynamics(NULL, ERR_Q, n, ERR_QD, n, ERR_QDD, n, tau, n), HYDROARM_NULL_POINTER, "hydroarm_inverse_dynamics: arm is NULL");
    FAILS(hydroarm_inverse_dynamics(arm, ERR_Q, n, NULL, n, ERR_QDD, n, tau, n), HYDROARM_NULL_POINTER, "hydroarm_inverse_dynamics: qd is NULL");
    FAILS(hydroarm_inverse_dynamics(arm, ERR_Q, n, ERR_QD, n, ERR_QDD, n, NULL, n), HYDROARM_NULL_POINTER, "hydroarm_inverse_dynamics: tau is NULL");
    FAILS(hydroarm_inverse_dynamics(arm, ERR_Q, n, ERR_QD, n, ERR_QDD, n, tau, n - 1), HYDROARM_BUFFER_TOO_SMALL,
          "hydroarm_inverse_dynamics: output tau has 3 entries; the result needs 4");
    FAILS(hydroarm_tool_jacobian(arm, ERR_Q, n, tau, 7), HYDROARM_BUFFER_TOO_SMALL, "hydroarm_tool_jacobian: output j has 7 entries; the result needs 12");
    snprintf(expected, sizeof expected, "hydroarm_closure: output z has 2 entries; the result needs %zu", c->nz);
    FAILS(hydroarm_closure(arm, ERR_Q, n, z, 2, NULL), HYDROARM_BUFFER_TOO_SMALL, expected);
    snprintf(expected, sizeof expected, "input y has 4 entries; this arm needs %zu", c->layout[6]);
    FAILS(hydroarm_hydraulic_rhs(arm, ERR_Q, n, ERR_QD, 3, 0.0, 0, tau, n, NULL), HYDROARM_WRONG_LENGTH, expected);
    FAILS(hydroarm_arm_from_preset(NULL, &other), HYDROARM_NULL_POINTER, "hydroarm_arm_from_preset: name is NULL");
    FAILS(hydroarm_arm_from_preset("compact-excavator", NULL), HYDROARM_NULL_POINTER, "hydroarm_arm_from_preset: out is NULL");
    FAILS(hydroarm_arm_from_toml("\xff\xfe", &other), HYDROARM_INVALID_ARGUMENT, "hydroarm_arm_from_toml: text is not UTF-8");
    size_t count = 0;
    FAILS(hydroarm_arm_count(arm, 99, &count), HYDROARM_INVALID_ARGUMENT, "hydroarm_arm_count: kind is not one of HYDROARM_COORDINATES ... HYDROARM_TRIANGLES");
    char small[3];
    size_t name_len = 0;
    snprintf(expected, sizeof expected, "hydroarm_arm_name: output buf has 3 entries; the result needs %zu", strlen(c->coordinate_names[0]) + 1);
    FAILS(hydroarm_arm_name(arm, HYDROARM_COORDINATES, 0, small, sizeof small, &name_len), HYDROARM_BUFFER_TOO_SMALL, expected);
    CHECK(name_len == strlen(c->coordinate_names[0]), "name length %zu", name_len);
    FAILS(hydroarm_arm_name(arm, HYDROARM_CYLINDERS, 3, small, sizeof small, NULL), HYDROARM_INVALID_ARGUMENT,
          "hydroarm_arm_name: index is not below the count of its kind");
    OK(hydroarm_arm_name(arm, HYDROARM_CYLINDERS, 2, NULL, 0, &name_len));
    CHECK(name_len == strlen("bucket_cylinder"), "length query: %zu", name_len);

    /* The last error: kept across successes, cut to a small buffer. */
    FAILS(hydroarm_inverse_dynamics(arm, ERR_Q_DEAD, n, ERR_QD, n, ERR_QDD, n, tau, n), HYDROARM_DEAD_POINT, MSG_DEAD_POINT);
    OK(hydroarm_inverse_dynamics(arm, ERR_Q, n, ERR_QD, n, ERR_QDD, n, tau, n));
    CHECK(hydroarm_last_error_status() == HYDROARM_DEAD_POINT, "a success keeps the last error");
    CHECK(strcmp(message(), MSG_DEAD_POINT) == 0, "a success keeps the last message");
    char cut[8];
    size_t full = hydroarm_last_error_message(cut, sizeof cut);
    CHECK(full == strlen(MSG_DEAD_POINT), "full length %zu", full);
    CHECK(strlen(cut) == 7 && strncmp(cut, MSG_DEAD_POINT, 7) == 0, "cut message '%s'", cut);
    CHECK(hydroarm_last_error_message(NULL, 0) == full, "length query");
    CHECK(strcmp(hydroarm_status_name(HYDROARM_DEAD_POINT), "HYDROARM_DEAD_POINT") == 0, "status name");
    CHECK(strcmp(hydroarm_status_name(12345), "HYDROARM_UNKNOWN_STATUS") == 0, "unknown status name");
    hydroarm_arm_free(NULL);
    hydroarm_arm_free(arm);
}

/* One handle, several threads: each computes every reference case's tau many
   times and fails one call in between (its own last error). */
typedef struct {
    const HydroarmArm *arm;
    const RefCase *c;
    int bad;
} Job;

static void *worker(void *p) {
    Job *j = p;
    double tau[HYDROARM_MAX_COORDS];
    for (int it = 0; it < 2000; it++) {
        if (hydroarm_inverse_dynamics(j->arm, j->c->q, j->c->n, j->c->qd, j->c->n, j->c->qdd, j->c->n, tau, j->c->n) != HYDROARM_OK ||
            memcmp(tau, j->c->tau, j->c->n * sizeof(double)) != 0) {
            j->bad++;
        }
        if (it == 1000) {
            char msg[HYDROARM_MESSAGE_CAPACITY + 1];
            if (hydroarm_inverse_dynamics(j->arm, ERR_Q_DEAD, 4, ERR_QD, 4, ERR_QDD, 4, tau, 4) != HYDROARM_DEAD_POINT) {
                j->bad++;
            }
            hydroarm_last_error_message(msg, sizeof msg);
            if (strcmp(msg, MSG_DEAD_POINT) != 0) {
                j->bad++;
            }
        }
    }
    return NULL;
}

static void check_threads(void) {
    const RefCase *c = excavator();
    HydroarmArm *arm = NULL;
    OK(hydroarm_arm_from_preset("compact-excavator", &arm));
    if (arm == NULL) {
        return;
    }
    enum { T = 4 };
    pthread_t th[T];
    Job jobs[T];
    for (int i = 0; i < T; i++) {
        jobs[i] = (Job){arm, c, 0};
        CHECK(pthread_create(&th[i], NULL, worker, &jobs[i]) == 0, "pthread_create");
    }
    for (int i = 0; i < T; i++) {
        pthread_join(th[i], NULL);
        CHECK(jobs[i].bad == 0, "thread %d: %d bad results", i, jobs[i].bad);
    }
    /* This thread's last error is none of the workers'. */
    CHECK(hydroarm_last_error_status() != HYDROARM_DEAD_POINT || strcmp(message(), MSG_DEAD_POINT) == 0, "per-thread last error");
    hydroarm_arm_free(arm);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s COMPACT_EXCAVATOR_TOML\n", argv[0]);
        return 2;
    }
    CHECK(hydroarm_version() == HYDROARM_VERSION, "library version %#x, header %#x", hydroarm_version(), (unsigned)HYDROARM_VERSION);
    char v[32];
    snprintf(v, sizeof v, "%d.%d.%d", HYDROARM_VERSION_MAJOR, HYDROARM_VERSION_MINOR, HYDROARM_VERSION_PATCH);
    CHECK(strcmp(hydroarm_version_string(), v) == 0, "version string %s vs %s", hydroarm_version_string(), v);
    for (size_t i = 0; i < REF_NCASES; i++) {
        check_case(&REF_CASES[i]);
    }
    check_sources(argv[1]);
    check_errors();
    check_threads();
    if (failures) {
        fprintf(stderr, "test_hydroarm: %d FAILED (%zu values compared)\n", failures, compared);
        return 1;
    }
    printf("test_hydroarm: ok: %zu cases, %zu values equal to the core's bit for bit; error paths and 4 threads ok\n", (size_t)REF_NCASES, compared);
    return 0;
}
