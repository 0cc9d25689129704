/*
 * A Cartesian impedance controller on the simulated UR5, with the generated kinematics and
 * task-space dynamics (generated/ur5/c, or `symdyn generate ur5 --target c`):
 *
 *     gcc -std=c99 -O2 -Igenerated/ur5/c examples/cartesian_impedance.c generated/ur5/c/ur5_dynamics.c -lm
 *
 * The controller holds a tool pose x_d with stiffness K and damping D, in base-frame axes at the
 * tool origin, on top of the arm's own task-space dynamics (Khatib 1987):
 *
 *     F = K e - D v + mu + p,    tau = J^T F
 *
 * with e = (p_d - p, orientation error), v = J qd the tool's twist, Lambda = ur5_task_inertia and
 * mu + p = ur5_task_bias. Since F = Lambda xdd + mu + p + W for the arm pushing on its surroundings
 * with the wrench W (base axes), the closed loop is Lambda xdd + D v + K e' = -W (e' = -e): a
 * mass-spring-damper that, at rest, yields K^-1 W from x_d. The arm is simulated by the generated
 * forward dynamics at 1 kHz; from t = 1 s the tool pushes with f_tip (tool frame) on a support.
 * The program checks that the tool settles where the stiffness says: p = p_d - K^-1 R f, R = R_d.
 */
#include <math.h>
#include <stdio.h>

#include "ur5_dynamics.h"

#define N UR5_DOF

/* y = A x for a row-major rows x cols matrix A; with `transpose`, y = A^T x. */
static void multiply(const double *A, int rows, int cols, const double *x, int transpose, double *y)
{
    for (int i = 0; i < (transpose ? cols : rows); ++i) {
        y[i] = 0.0;
        for (int k = 0; k < (transpose ? rows : cols); ++k) {
            y[i] += (transpose ? A[k * cols + i] : A[i * cols + k]) * x[k];
        }
    }
}

/* The pose error (p_d - p; 1/2 sum_i r_i x r_di) of T from T_d, base axes (Siciliano et al. 3.7.3):
   zero exactly when T = T_d, the rotation vector from R to R_d for small errors. */
static void pose_error(const double *T, const double *T_d, double *e)
{
    for (int i = 0; i < 3; ++i) {
        e[i] = T_d[4 * i + 3] - T[4 * i + 3];
        e[3 + i] = 0.0;
    }
    for (int c = 0; c < 3; ++c) { /* columns r_c of R and r_dc of R_d */
        const double r[3] = {T[c], T[4 + c], T[8 + c]}, d[3] = {T_d[c], T_d[4 + c], T_d[8 + c]};
        e[3] += 0.5 * (r[1] * d[2] - r[2] * d[1]);
        e[4] += 0.5 * (r[2] * d[0] - r[0] * d[2]);
        e[5] += 0.5 * (r[0] * d[1] - r[1] * d[0]);
    }
}

int main(void)
{
    const double dt = 1e-3;
    const double K[6] = {800.0, 800.0, 800.0, 60.0, 60.0, 60.0}; /* N/m, N m/rad */
    const double f_push[6] = {5.0, -3.0, 8.0, 0.0, 0.0, 0.0};    /* force then moment, tool frame */
    const double q_d[N] = {0.3, -1.2, 1.5, -1.9, -1.5, 0.4};     /* the pose to hold is T(q_d) */
    double q[N] = {0.25, -1.1, 1.4, -1.8, -1.6, 0.5}, qd[N] = {0};
    double T_d[16], T[16], J[6 * N], Lambda[36], mu_p[6], F_arm[3], e[6], v[6], F[6];
    double tau[N], qdd[N], friction[N];

    ur5_forward_kinematics(q_d, T_d);
    for (int step = 0; step < 4000; ++step) {
        const double *f_tip = step >= 1000 ? f_push : NULL;
        ur5_forward_kinematics(q, T);
        ur5_jacobian(q, J);
        ur5_task_inertia(q, Lambda);
        ur5_task_bias(q, qd, mu_p);
        pose_error(T, T_d, e);
        multiply(J, 6, N, qd, 0, v);
        for (int i = 0; i < 6; ++i) { /* damping ratio 1 on the diagonal of Lambda */
            F[i] = K[i] * e[i] - 2.0 * sqrt(K[i] * Lambda[7 * i]) * v[i] + mu_p[i];
        }
        multiply(J, 6, N, F, 1, tau);
        ur5_friction(qd, friction); /* compensated in joint space (zero for this model) */
        for (int i = 0; i < N; ++i) {
            tau[i] += friction[i];
        }
        ur5_forward_dynamics(q, qd, tau, f_tip, qdd);
        for (int i = 0; i < N; ++i) { /* semi-implicit Euler */
            qd[i] += dt * qdd[i];
            q[i] += dt * qd[i];
        }
    }

    /* where the spring balances the push: p_d - K^-1 R f, orientation R_d */
    ur5_forward_kinematics(q, T);
    for (int i = 0; i < 3; ++i) { /* R f */
        F_arm[i] = T[4 * i] * f_push[0] + T[4 * i + 1] * f_push[1] + T[4 * i + 2] * f_push[2];
    }
    double deviation = 0.0, deflection = 0.0;
    for (int i = 0; i < 3; ++i) {
        const double expected = T_d[4 * i + 3] - F_arm[i] / K[i];
        deviation = fmax(deviation, fabs(T[4 * i + 3] - expected));
        deflection = fmax(deflection, fabs(F_arm[i] / K[i]));
    }
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            deviation = fmax(deviation, fabs(T[4 * i + j] - T_d[4 * i + j]));
        }
    }
    printf("tool deflected by %.2f mm under the push; off the stiffness prediction by %.1e\n", 1e3 * deflection, deviation);
    return deviation < 1e-6 ? 0 : 1;
}
