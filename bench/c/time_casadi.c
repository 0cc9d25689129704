/*
 * Timing harness of bench_pin_casadi.py for generated C: symdyn's (ROBOT_HEADER, functions
 * SYMDYN(name)) and Pinocchio's through CasADi (pin_casadi.h from pin_casadi_codegen.cpp), on the
 * states of bench_config.h, with the timing scheme of the project's bench/c/bench_timing.h (median
 * over ROUNDS rounds of ns per call over NSTATES states). Each generated file is its own translation
 * unit (no inlining into the loop). The first NCHECK states' results are printed as
 * "value <label>#<k>": symdyn's row-major, CasADi's column-major as it writes them.
 * symdyn's forward dynamics gets TAU (its friction F(qd) is inside), CasADi's aba TAU_RIGID =
 * TAU - F(qd), so that the two compute the same qdd.
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "bench_config.h"
#include "bench_timing.h"
#include ROBOT_HEADER
#include "pin_casadi.h"

/* One call of a CasADi function NAME on inputs A, B, C (0 for none) with outputs O1, O2. */
#define CALL3(NAME, A, B, C, O1, O2)                                                  \
    (NAME##_arg[0] = (A), NAME##_arg[1] = (B), NAME##_arg[2] = (C), NAME##_res[0] = (O1), \
     NAME##_res[1] = (O2), NAME(NAME##_arg, NAME##_res, NAME##_iw, NAME##_w, 0))

int main(void)
{
    static double tau[DOF], M[DOF * DOF], qdd[DOF], C[DOF * DOF], dtau[2 * DOF * DOF];
    char label[64];
    CASADI_WORK(pin_rnea);
    CASADI_WORK(pin_crba);
    CASADI_WORK(pin_aba);
    CASADI_WORK(pin_coriolis);
    CASADI_WORK(pin_rnea_derivatives);

    for (int k = 0; k < NCHECK; ++k) {
#define SHOW(NAME, X, SIZE) (snprintf(label, sizeof label, "%s#%d", NAME, k), print_values(label, X, SIZE))
        SYMDYN(inverse_dynamics)(Q[k], QD[k], QDD[k], NULL, tau);
        SHOW("inverse_dynamics", tau, DOF);
        SYMDYN(mass_matrix)(Q[k], M);
        SHOW("mass_matrix", M, DOF * DOF);
        SYMDYN(forward_dynamics)(Q[k], QD[k], TAU[k], NULL, qdd);
        SHOW("forward_dynamics", qdd, DOF);
        SYMDYN(coriolis_matrix)(Q[k], QD[k], C);
        SHOW("coriolis_matrix", C, DOF * DOF);
        SYMDYN(inverse_dynamics_derivatives)(Q[k], QD[k], QDD[k], dtau);
        SHOW("inverse_dynamics_derivatives", dtau, 2 * DOF * DOF);
        CALL3(pin_rnea, Q[k], QD[k], QDD[k], tau, 0);
        SHOW("pin_rnea", tau, DOF);
        CALL3(pin_crba, Q[k], 0, 0, M, 0);
        SHOW("pin_crba", M, DOF * DOF);
        CALL3(pin_aba, Q[k], QD[k], TAU_RIGID[k], qdd, 0);
        SHOW("pin_aba", qdd, DOF);
        CALL3(pin_coriolis, Q[k], QD[k], 0, C, 0);
        SHOW("pin_coriolis", C, DOF * DOF);
        CALL3(pin_rnea_derivatives, Q[k], QD[k], QDD[k], dtau, dtau + DOF * DOF);
        SHOW("pin_rnea_derivatives", dtau, 2 * DOF * DOF);
#undef SHOW
    }

    for (int warm = 0; warm < 2; ++warm) { /* the second pass's lines win (bench_c.run_harness) */
        MEASURE("inverse_dynamics", tau, SYMDYN(inverse_dynamics)(Q[k], QD[k], QDD[k], NULL, tau));
        MEASURE("mass_matrix", M, SYMDYN(mass_matrix)(Q[k], M));
        MEASURE("forward_dynamics", qdd, SYMDYN(forward_dynamics)(Q[k], QD[k], TAU[k], NULL, qdd));
        MEASURE("coriolis_matrix", C, SYMDYN(coriolis_matrix)(Q[k], QD[k], C));
        MEASURE("inverse_dynamics_derivatives", dtau, SYMDYN(inverse_dynamics_derivatives)(Q[k], QD[k], QDD[k], dtau));
        MEASURE("pin_rnea", tau, CALL3(pin_rnea, Q[k], QD[k], QDD[k], tau, 0));
        MEASURE("pin_crba", M, CALL3(pin_crba, Q[k], 0, 0, M, 0));
        MEASURE("pin_aba", qdd, CALL3(pin_aba, Q[k], QD[k], TAU_RIGID[k], qdd, 0));
        MEASURE("pin_coriolis", C, CALL3(pin_coriolis, Q[k], QD[k], 0, C, 0));
        MEASURE("pin_rnea_derivatives", dtau, CALL3(pin_rnea_derivatives, Q[k], QD[k], QDD[k], dtau, dtau + DOF * DOF));
    }
    return sink == 12345.0;
}
