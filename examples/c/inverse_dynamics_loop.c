/*
 * A 1 kHz inverse-dynamics loop in C: the compact excavator follows a
 * smooth trajectory for one second (1000 steps of 1 ms); each step computes
 * the actuator forces that give the motion (slew torque, three cylinder
 * forces) and the time the call took. Prints the forces every 100 ms and
 * the per-call time.
 *
 * Build (from the repository root, after cargo build -p hydroarm-c --release):
 *   cc -O2 -Icrates/hydroarm-c/include examples/c/inverse_dynamics_loop.c \
 *      target/release/libhydroarm_c.a -lpthread -ldl -lm -o id_loop
 */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include "hydroarm.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int fail(const char *what, HydroarmStatus st) {
    char msg[HYDROARM_MESSAGE_CAPACITY + 1];
    hydroarm_last_error_message(msg, sizeof msg);
    fprintf(stderr, "%s: %s: %s\n", what, hydroarm_status_name(st), msg);
    return 1;
}

int main(void) {
    if (hydroarm_version() >> 16 != HYDROARM_VERSION_MAJOR) {
        fprintf(stderr, "library %s does not serve this header\n", hydroarm_version_string());
        return 1;
    }
    HydroarmArm *arm = NULL;
    HydroarmStatus st = hydroarm_arm_from_preset("compact-excavator", &arm);
    if (st != HYDROARM_OK) {
        return fail("hydroarm_arm_from_preset", st);
    }
    size_t n = 0;
    hydroarm_arm_count(arm, HYDROARM_COORDINATES, &n); /* 4: slew, boom, stick, bucket */
    double lo[HYDROARM_MAX_COORDS], hi[HYDROARM_MAX_COORDS];
    hydroarm_arm_limits(arm, lo, n, hi, n);

    /* q(t) = c + a sin(w t + phase): the strokes around mid-travel, the slew around 0. */
    double c[HYDROARM_MAX_COORDS], a[HYDROARM_MAX_COORDS];
    for (size_t i = 0; i < n; i++) {
        int finite = isfinite(lo[i]) && isfinite(hi[i]);
        c[i] = finite ? 0.5 * (lo[i] + hi[i]) : 0.0;
        a[i] = finite ? 0.2 * (hi[i] - lo[i]) : 0.5;
    }
    const double dt = 1e-3, w = 2.0 * 3.14159265358979323846 * 0.5;
    enum { STEPS = 1000 };
    static double took[STEPS];
    double q[HYDROARM_MAX_COORDS], qd[HYDROARM_MAX_COORDS], qdd[HYDROARM_MAX_COORDS], tau[HYDROARM_MAX_COORDS];

    printf("  t [s]   slew [N m]    boom [N]   stick [N]  bucket [N]\n");
    for (int k = 0; k < STEPS; k++) {
        double t = k * dt;
        for (size_t i = 0; i < n; i++) {
            double ph = w * t + 0.7 * (double)i;
            q[i] = c[i] + a[i] * sin(ph);
            qd[i] = a[i] * w * cos(ph);
            qdd[i] = -a[i] * w * w * sin(ph);
        }
        double t0 = now_ns();
        st = hydroarm_inverse_dynamics(arm, q, n, qd, n, qdd, n, tau, n);
        took[k] = now_ns() - t0;
        if (st != HYDROARM_OK) {
            return fail("hydroarm_inverse_dynamics", st);
        }
        if (k % 100 == 0) {
            printf("%7.3f %12.1f %11.1f %11.1f %11.1f\n", t, tau[0], tau[1], tau[2], tau[3]);
        }
    }
    qsort(took, STEPS, sizeof took[0], cmp);
    printf("inverse dynamics per call (%d calls): min %.0f ns, median %.0f ns, p99 %.0f ns, max %.0f ns\n", STEPS, took[0],
           took[STEPS / 2], took[STEPS * 99 / 100], took[STEPS - 1]);
    hydroarm_arm_free(arm);
    return 0;
}
