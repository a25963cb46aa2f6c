/* Drives the no_std static library (src/lib.rs) from C: for each preset
 * and a few states, inverse dynamics and the forward dynamics of its
 * result. Prints every number (%.17g) for scripts/check-no-std to compare
 * with the std build's, and fails if forward dynamics does not give back
 * q̈ to 1e-9 (relative to max(1, |q̈|∞)) or a call's status is not the
 * expected one. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>

int hydroarm_no_std_dynamics(const char *preset, size_t *n, const double *q, const double *qd,
                             const double *qdd, double *tau, double *qdd_back);

struct sample {
    const char *preset;
    double q[7], qd[7], qdd[7];
    int status; /* expected: 0, or 2 for a state the arm cannot take */
};

int main(void) {
    /* q, q̇, q̈ in SI units: slew angle (rad), strokes (m), their rates. */
    const struct sample samples[] = {
        {"my-hoan-2019", {0.3, 0.2, 0.25}, {0.1, 0.01, -0.02}, {0.5, 0.1, -0.2}, 0},
        {"my-hoan-2019", {-1.0, 0.2, 0.3}, {-0.2, -0.03, 0.02}, {0.0, 0.0, 0.0}, 0},
        /* loop 1 cannot close at these strokes: an error, not a NaN */
        {"my-hoan-2019", {-1.0, 0.3, 0.15}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, 2},
        {"compact-excavator", {0.0, 0.2, 0.25, 0.2}, {0.1, 0.01, -0.02, 0.0}, {0.0, 0.0, 0.0, 0.0}, 0},
        {"compact-excavator", {0.4, 0.1, 0.4, 0.3}, {-0.1, 0.02, 0.03, -0.05}, {0.3, -0.2, 0.1, 0.4}, 0},
        {"patu-655-crane", {0.1, 0.3, 0.4}, {0.05, 0.02, -0.01}, {0.1, 0.05, 0.0}, 0},
        {"patu-655-crane", {-2.0, 0.45, 0.6}, {0.3, -0.01, 0.04}, {0.0, 0.2, -0.1}, 0},
    };
    int failures = 0;
    for (size_t s = 0; s < sizeof samples / sizeof samples[0]; s++) {
        const struct sample *x = &samples[s];
        double tau[7], back[7];
        size_t n = 0;
        int rc = hydroarm_no_std_dynamics(x->preset, &n, x->q, x->qd, x->qdd, tau, back);
        if (rc != x->status) {
            fprintf(stderr, "%s sample %zu: status %d, expected %d\n", x->preset, s, rc, x->status);
            failures++;
        }
        if (rc != 0) {
            printf("%s %zu status %d\n", x->preset, s, rc);
            continue;
        }
        double scale = 1.0, err = 0.0;
        for (size_t i = 0; i < n; i++) {
            scale = fmax(scale, fabs(x->qdd[i]));
            err = fmax(err, fabs(back[i] - x->qdd[i]));
        }
        if (err > 1e-9 * scale) {
            fprintf(stderr, "%s sample %zu: forward dynamics gives back qdd to %g\n", x->preset, s, err);
            failures++;
        }
        printf("%s %zu tau", x->preset, s);
        for (size_t i = 0; i < n; i++) printf(" %.17g", tau[i]);
        printf(" qdd");
        for (size_t i = 0; i < n; i++) printf(" %.17g", back[i]);
        printf("\n");
    }
    return failures != 0;
}
