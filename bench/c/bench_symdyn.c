/*
 * Timing harness for symdyn's generated C functions (bench/bench_c.py writes bench_config.h and
 * compiles this file with the generated source). For each function: ROUNDS rounds, each calling
 * the function once on every one of the NSTATES states; the time of a round over NSTATES is one
 * sample; the median sample is printed in nanoseconds per call. The first state's results are
 * printed too, so that the driver can check both harnesses evaluate the same robot.
 * The regressor Y (DOF x NSTANDARD) and base regressor Y_b (DOF x NBASE) are sized by the robot
 * header's own parameter counts (bench_config.h names them).
 * The kinematics of the tool frame (forward_kinematics, the two Jacobians, Jdot qd, the task-space
 * inertia and bias; the last two assume six task rows) are timed the same way.
 * With FLOATING_BASE defined (a free-flyer root: Q holds NQ coordinates, the other vectors DOF = nv),
 * only the terms a floating base has are timed: inverse dynamics, M, V, G, forward dynamics.
 * With CASADI_HEADER defined, the CasADi-generated functions rnea, inverse_dynamics (symdyn's
 * to_casadi) and, with CASADI_FRICTION, rnea_friction are timed the same way (inputs q, qd, qdd,
 * then f_tip = NULL, which CasADi's code reads as zeros).
 */
#define _POSIX_C_SOURCE 199309L

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "bench_config.h"
#include "bench_timing.h"
#include ROBOT_HEADER
#ifdef CASADI_HEADER
#include CASADI_HEADER
#endif

#ifdef CASADI_HEADER
/* One call of a CasADi-generated function on state k (inputs q, qd, qdd; the rest NULL). */
#define CASADI_CALL(NAME, k, OUT)                                                \
    (NAME##_arg[0] = Q[k], NAME##_arg[1] = QD[k], NAME##_arg[2] = QDD[k],        \
     NAME##_res[0] = OUT, NAME(NAME##_arg, NAME##_res, NAME##_iw, NAME##_w, 0))
#endif

int main(void)
{
    double tau[DOF], M[DOF * DOF], C[DOF * DOF], V[DOF], G[DOF], qdd[DOF];
    static double Y[DOF * NSTANDARD], Yb[DOF * NBASE];
    double T[16], J[6 * DOF], J_tool[6 * DOF], Jdot_qd[6], Lambda[36], mu_p[6];

    SYMDYN(inverse_dynamics)(Q[0], QD[0], QDD[0], NULL, tau);
    print_values("inverse_dynamics", tau, DOF);
    SYMDYN(mass_matrix)(Q[0], M);
    print_values("mass_matrix", M, DOF * DOF);
#ifdef FLOATING_BASE
    SYMDYN(coriolis_vector)(Q[0], QD[0], V);
    print_values("coriolis_vector", V, DOF);
    SYMDYN(gravity_vector)(Q[0], G);
    print_values("gravity_vector", G, DOF);
    SYMDYN(forward_dynamics)(Q[0], QD[0], TAU[0], NULL, qdd);
    print_values("forward_dynamics", qdd, DOF);
    for (int warm = 0; warm < 2; ++warm) {
        MEASURE("inverse_dynamics", tau, SYMDYN(inverse_dynamics)(Q[k], QD[k], QDD[k], NULL, tau));
        MEASURE("mass_matrix", M, SYMDYN(mass_matrix)(Q[k], M));
        MEASURE("coriolis_vector", V, SYMDYN(coriolis_vector)(Q[k], QD[k], V));
        MEASURE("gravity_vector", G, SYMDYN(gravity_vector)(Q[k], G));
        MEASURE("forward_dynamics", qdd, SYMDYN(forward_dynamics)(Q[k], QD[k], TAU[k], NULL, qdd));
    }
    (void)C, (void)Y, (void)Yb, (void)T, (void)J, (void)J_tool, (void)Jdot_qd, (void)Lambda, (void)mu_p;
#else
    SYMDYN(coriolis_matrix)(Q[0], QD[0], C);
    print_values("coriolis_matrix", C, DOF * DOF);
    SYMDYN(forward_dynamics)(Q[0], QD[0], TAU[0], NULL, qdd);
    print_values("forward_dynamics", qdd, DOF);
    SYMDYN(regressor)(Q[0], QD[0], QDD[0], Y);
    print_values("regressor", Y, DOF * NSTANDARD);
    SYMDYN(base_regressor)(Q[0], QD[0], QDD[0], Yb);
    print_values("base_regressor", Yb, DOF * NBASE);
    SYMDYN(forward_kinematics)(Q[0], T);
    print_values("forward_kinematics", T, 16);
    SYMDYN(jacobian)(Q[0], J);
    print_values("jacobian", J, 6 * DOF);
    SYMDYN(tool_jacobian)(Q[0], J_tool);
    print_values("tool_jacobian", J_tool, 6 * DOF);
    SYMDYN(jacobian_dot_qd)(Q[0], QD[0], Jdot_qd);
    print_values("jacobian_dot_qd", Jdot_qd, 6);

#ifdef CASADI_HEADER
    CASADI_WORK(rnea);
    CASADI_WORK(inverse_dynamics);
    CASADI_CALL(rnea, 0, tau);
    print_values("casadi_rnea", tau, DOF);
    CASADI_CALL(inverse_dynamics, 0, tau);
    print_values("casadi_inverse_dynamics", tau, DOF);
#ifdef CASADI_FRICTION
    CASADI_WORK(rnea_friction);
    CASADI_CALL(rnea_friction, 0, tau);
    print_values("casadi_rnea_friction", tau, DOF);
#endif
#endif

    for (int warm = 0; warm < 2; ++warm) {
        MEASURE("inverse_dynamics", tau, SYMDYN(inverse_dynamics)(Q[k], QD[k], QDD[k], NULL, tau));
        MEASURE("mass_matrix", M, SYMDYN(mass_matrix)(Q[k], M));
        MEASURE("coriolis_vector", V, SYMDYN(coriolis_vector)(Q[k], QD[k], V));
        MEASURE("coriolis_matrix", C, SYMDYN(coriolis_matrix)(Q[k], QD[k], C));
        MEASURE("gravity_vector", G, SYMDYN(gravity_vector)(Q[k], G));
        MEASURE("forward_dynamics", qdd, SYMDYN(forward_dynamics)(Q[k], QD[k], TAU[k], NULL, qdd));
        MEASURE("regressor", Y, SYMDYN(regressor)(Q[k], QD[k], QDD[k], Y));
        MEASURE("base_regressor", Yb, SYMDYN(base_regressor)(Q[k], QD[k], QDD[k], Yb));
        MEASURE("forward_kinematics", T, SYMDYN(forward_kinematics)(Q[k], T));
        MEASURE("jacobian", J, SYMDYN(jacobian)(Q[k], J));
        MEASURE("tool_jacobian", J_tool, SYMDYN(tool_jacobian)(Q[k], J_tool));
        MEASURE("jacobian_dot_qd", Jdot_qd, SYMDYN(jacobian_dot_qd)(Q[k], QD[k], Jdot_qd));
        MEASURE("task_inertia", Lambda, SYMDYN(task_inertia)(Q[k], Lambda));
        MEASURE("task_bias", mu_p, SYMDYN(task_bias)(Q[k], QD[k], mu_p));
#ifdef CASADI_HEADER
        MEASURE("casadi_rnea", tau, CASADI_CALL(rnea, k, tau));
        MEASURE("casadi_inverse_dynamics", tau, CASADI_CALL(inverse_dynamics, k, tau));
#ifdef CASADI_FRICTION
        MEASURE("casadi_rnea_friction", tau, CASADI_CALL(rnea_friction, k, tau));
#endif
#endif
    }
#endif
    return sink == 12345.0;
}
