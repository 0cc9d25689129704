/*
 * Timing harness for symdyn's generated closed-chain forward dynamics (bench/bench_loops.py writes
 * bench_loops_config.h with the robot's header, its prefix and the states, and compiles this file
 * with the generated source): constrained_forward_dynamics, and with it constraint_forces and
 * constrained_inverse_dynamics, timed as bench_symdyn.c times its functions; the first state's
 * qdd is printed for the driver to compare with Pinocchio's.
 */
#define _POSIX_C_SOURCE 199309L

#include "bench_loops_config.h"
#include "bench_timing.h"
#include ROBOT_HEADER

int main(void)
{
    double qdd[DOF], lam[NLOOP_ROWS], tau_a[NACTUATED];

    SYMDYN(constrained_forward_dynamics)(Q[0], QD[0], TAU[0], qdd);
    print_values("qdd", qdd, DOF);
    for (int warm = 0; warm < 2; ++warm) {
        MEASURE("constrained_forward_dynamics", qdd, SYMDYN(constrained_forward_dynamics)(Q[k], QD[k], TAU[k], qdd));
        MEASURE("constraint_forces", lam, SYMDYN(constraint_forces)(Q[k], QD[k], TAU[k], lam));
#ifdef HAS_INVERSE
        MEASURE("constrained_inverse_dynamics", tau_a, SYMDYN(constrained_inverse_dynamics)(Q[k], QD[k], QDD[k], tau_a));
#endif
    }
    (void)tau_a;
    return 0;
}
