/*
 * Timing harness of bench/bench_derivatives.py for symdyn's generated C: inverse dynamics, the mass
 * and Coriolis matrices and the two derivative functions, and the CasADi-generated C of
 * derivatives (CasADi's jacobian of symdyn's CasADi graph, and symdyn's explicit derivative
 * Functions). Same timing scheme as bench_symdyn.c: ROUNDS rounds over NSTATES states, the median
 * ns per call printed; the first state's results printed for the driver's check.
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "bench_config.h"
#include "bench_timing.h"
#include ROBOT_HEADER
#include "casadi_derivatives.h"


/* One call on state k: inputs q, qd and THIRD (QDD or TAU); CasADi writes column-major. */
#define CASADI_CALL(NAME, k, THIRD, OUT)                                         \
    (NAME##_arg[0] = Q[k], NAME##_arg[1] = QD[k], NAME##_arg[2] = THIRD[k],      \
     NAME##_res[0] = OUT, NAME(NAME##_arg, NAME##_res, NAME##_iw, NAME##_w, 0))

int main(void)
{
    double tau[DOF], M[DOF * DOF], C[DOF * DOF];
    static double dtau[DOF * 2 * DOF], dqdd[DOF * 3 * DOF];
    SYMDYN(inverse_dynamics)(Q[0], QD[0], QDD[0], NULL, tau);
    print_values("inverse_dynamics", tau, DOF);
    SYMDYN(mass_matrix)(Q[0], M);
    print_values("mass_matrix", M, DOF * DOF);
    SYMDYN(coriolis_matrix)(Q[0], QD[0], C);
    print_values("coriolis_matrix", C, DOF * DOF);
    SYMDYN(inverse_dynamics_derivatives)(Q[0], QD[0], QDD[0], dtau);
    print_values("inverse_dynamics_derivatives", dtau, 2 * DOF * DOF);
    SYMDYN(forward_dynamics_derivatives)(Q[0], QD[0], TAU[0], dqdd);
    print_values("forward_dynamics_derivatives", dqdd, 3 * DOF * DOF);
    CASADI_WORK(casadi_jacobian_id);
    CASADI_WORK(casadi_jacobian_fd);
    CASADI_WORK(casadi_explicit_id);
    CASADI_WORK(casadi_explicit_fd);
    CASADI_CALL(casadi_jacobian_id, 0, QDD, dtau);
    print_values("casadi_jacobian_id", dtau, 2 * DOF * DOF);
    CASADI_CALL(casadi_jacobian_fd, 0, TAU, dqdd);
    print_values("casadi_jacobian_fd", dqdd, 3 * DOF * DOF);
    CASADI_CALL(casadi_explicit_id, 0, QDD, dtau);
    print_values("casadi_explicit_id", dtau, 2 * DOF * DOF);
    CASADI_CALL(casadi_explicit_fd, 0, TAU, dqdd);
    print_values("casadi_explicit_fd", dqdd, 3 * DOF * DOF);

    for (int warm = 0; warm < 2; ++warm) {
        MEASURE("inverse_dynamics", tau, SYMDYN(inverse_dynamics)(Q[k], QD[k], QDD[k], NULL, tau));
        MEASURE("mass_matrix", M, SYMDYN(mass_matrix)(Q[k], M));
        MEASURE("coriolis_matrix", C, SYMDYN(coriolis_matrix)(Q[k], QD[k], C));
        MEASURE("inverse_dynamics_derivatives", dtau, SYMDYN(inverse_dynamics_derivatives)(Q[k], QD[k], QDD[k], dtau));
        MEASURE("forward_dynamics_derivatives", dqdd, SYMDYN(forward_dynamics_derivatives)(Q[k], QD[k], TAU[k], dqdd));
        MEASURE("casadi_jacobian_id", dtau, CASADI_CALL(casadi_jacobian_id, k, QDD, dtau));
        MEASURE("casadi_jacobian_fd", dqdd, CASADI_CALL(casadi_jacobian_fd, k, TAU, dqdd));
        MEASURE("casadi_explicit_id", dtau, CASADI_CALL(casadi_explicit_id, k, QDD, dtau));
        MEASURE("casadi_explicit_fd", dqdd, CASADI_CALL(casadi_explicit_fd, k, TAU, dqdd));
    }
    return sink == 12345.0;
}
