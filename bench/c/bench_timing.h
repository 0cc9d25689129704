/*
 * The timing scheme the C harnesses share (bench_symdyn.c, bench_derivatives.c): MEASURE prints the
 * median over ROUNDS rounds of ns per call over NSTATES states, print_values the "value <label>
 * <numbers>" lines the drivers check. Include after bench_config.h (ROUNDS, NSTATES).
 */
#ifndef BENCH_TIMING_H
#define BENCH_TIMING_H

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return 1e9 * (double)t.tv_sec + (double)t.tv_nsec;
}

static int compare(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *samples, int count)
{
    qsort(samples, (size_t)count, sizeof samples[0], compare);
    return samples[count / 2];
}

static volatile double sink;

/* Median ns per call of CALL (which writes OUT) over ROUNDS rounds of NSTATES states (index k). */
#define MEASURE(label, OUT, CALL)                                                \
    do {                                                                         \
        static double samples[ROUNDS];                                           \
        double acc = 0.0;                                                        \
        for (int r = 0; r < ROUNDS; ++r) {                                       \
            const double t0 = now_ns();                                          \
            for (int k = 0; k < NSTATES; ++k) {                                  \
                CALL;                                                            \
                acc += OUT[0];                                                   \
            }                                                                    \
            samples[r] = (now_ns() - t0) / NSTATES;                              \
        }                                                                        \
        sink += acc;                                                             \
        printf("time %s %.2f\n", label, median(samples, ROUNDS));               \
    } while (0)

static void print_values(const char *label, const double *x, int size)
{
    printf("value %s", label);
    for (int i = 0; i < size; ++i) {
        printf(" %.17g", x[i]);
    }
    printf("\n");
}

/* Work arrays for one CasADi-generated function, sized by its NAME_work. */
#define CASADI_WORK(NAME)                                                        \
    casadi_int NAME##_sz[4];                                                     \
    NAME##_work(&NAME##_sz[0], &NAME##_sz[1], &NAME##_sz[2], &NAME##_sz[3]);     \
    const casadi_real **NAME##_arg = calloc((size_t)NAME##_sz[0] + 4, sizeof(casadi_real *)); \
    casadi_real **NAME##_res = calloc((size_t)NAME##_sz[1] + 1, sizeof(casadi_real *));       \
    casadi_int *NAME##_iw = calloc((size_t)NAME##_sz[2] + 1, sizeof(casadi_int));             \
    casadi_real *NAME##_w = calloc((size_t)NAME##_sz[3] + 1, sizeof(casadi_real))

#endif
