/*
 * Timing harness of the generated C's _batch functions (bench/bench_batch.py writes
 * bench_config.h: ROBOT_HEADER, SYMDYN(name), NQ, DOF, COUNT, ROUNDS): per state, the scalar
 * function called on COUNT states stored one after another against its _batch twin on the same
 * states as structures of arrays, for M, inverse dynamics (f_tip NULL) and forward dynamics. Prints
 * "time <function>_scalar|_batch <median ns per state>" and "gap <function> <max |batch - scalar|
 * relative to max |scalar|>". States: q, qd, qdd uniform in (-pi, pi), tau in (-10, 10), from a
 * fixed linear congruential generator (a floating base's quaternion normalized).
 */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "bench_config.h"
#include "bench_timing.h"
#include ROBOT_HEADER

#define PI 3.14159265358979323846

static unsigned long long seed = 12345;

static double uniform(double a, double b)
{
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return a + (b - a) * (double)(seed >> 11) / 9007199254740992.0;
}

/* the (count, n) array `aos` as the n x count array `soa` */
static void transpose(const double *aos, int n, double *soa)
{
    for (int k = 0; k < COUNT; ++k) {
        for (int i = 0; i < n; ++i) {
            soa[i * COUNT + k] = aos[k * n + i];
        }
    }
}

static double gap(const double *scalar, const double *batch, int size)
{
    double error = 0.0, scale = 1e-300;
    for (int k = 0; k < COUNT; ++k) {
        for (int i = 0; i < size; ++i) {
            error = fmax(error, fabs(scalar[k * size + i] - batch[i * COUNT + k]));
            scale = fmax(scale, fabs(scalar[k * size + i]));
        }
    }
    return error / scale;
}

#define TIME(label, BODY)                                                        \
    do {                                                                         \
        static double samples[ROUNDS];                                           \
        for (int r = 0; r < ROUNDS; ++r) {                                       \
            const double t0 = now_ns();                                          \
            BODY;                                                                \
            samples[r] = (now_ns() - t0) / COUNT;                                \
        }                                                                        \
        printf("time %s %.2f\n", label, median(samples, ROUNDS));               \
    } while (0)

int main(void)
{
    double *q = malloc(sizeof(double) * COUNT * NQ), *Q = malloc(sizeof(double) * COUNT * NQ);
    double *x[3], *X[3]; /* qd, qdd, tau and their transposes */
    double *out = malloc(sizeof(double) * COUNT * DOF * DOF), *OUT = malloc(sizeof(double) * COUNT * DOF * DOF);
    for (int k = 0; k < COUNT * NQ; ++k) {
        q[k] = uniform(-PI, PI);
    }
    if (NQ != DOF) { /* a floating base: a unit quaternion */
        for (int k = 0; k < COUNT; ++k) {
            double *u = q + k * NQ + 3, norm = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2] + u[3] * u[3]);
            for (int i = 0; i < 4; ++i) {
                u[i] /= norm;
            }
        }
    }
    for (int j = 0; j < 3; ++j) {
        x[j] = malloc(sizeof(double) * COUNT * DOF);
        X[j] = malloc(sizeof(double) * COUNT * DOF);
        for (int k = 0; k < COUNT * DOF; ++k) {
            x[j][k] = j == 2 ? uniform(-10.0, 10.0) : uniform(-PI, PI);
        }
        transpose(x[j], DOF, X[j]);
    }
    transpose(q, NQ, Q);

    TIME("mass_matrix_scalar", for (int k = 0; k < COUNT; ++k) SYMDYN(mass_matrix)(q + k * NQ, out + k * DOF * DOF));
    TIME("mass_matrix_batch", SYMDYN(mass_matrix_batch)(COUNT, Q, OUT));
    printf("gap mass_matrix %.3g\n", gap(out, OUT, DOF * DOF));
    TIME("inverse_dynamics_scalar", for (int k = 0; k < COUNT; ++k)
         SYMDYN(inverse_dynamics)(q + k * NQ, x[0] + k * DOF, x[1] + k * DOF, NULL, out + k * DOF));
    TIME("inverse_dynamics_batch", SYMDYN(inverse_dynamics_batch)(COUNT, Q, X[0], X[1], NULL, OUT));
    printf("gap inverse_dynamics %.3g\n", gap(out, OUT, DOF));
    TIME("forward_dynamics_scalar", for (int k = 0; k < COUNT; ++k)
         SYMDYN(forward_dynamics)(q + k * NQ, x[0] + k * DOF, x[2] + k * DOF, NULL, out + k * DOF));
    TIME("forward_dynamics_batch", SYMDYN(forward_dynamics_batch)(COUNT, Q, X[0], X[2], NULL, OUT));
    printf("gap forward_dynamics %.3g\n", gap(out, OUT, DOF));
    return 0;
}
