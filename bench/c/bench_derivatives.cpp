// Timing harness of bench/bench_derivatives.py for Pinocchio's C++ algorithms on the robot of
// bench_config.h (the Pinocchio model of a URDF, its joint types RX/RY/RZ or unaligned as
// Pinocchio's URDF parser chose them): rnea, crba, computeCoriolisMatrix, computeRNEADerivatives,
// computeABADerivatives. Same states and timing scheme as bench_derivatives.c.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>

#include "bench_config.h"
#include "bench_timing.hpp"

namespace {

using bench::measure;
using bench::print_values;


Eigen::MatrixXd symmetric(const Eigen::MatrixXd &upper)
{
    Eigen::MatrixXd out = upper;
    out.triangularView<Eigen::StrictlyLower>() = upper.transpose().triangularView<Eigen::StrictlyLower>();
    return out;
}

}  // namespace

int main()
{
    namespace pin = pinocchio;
    pin::Model model;
    pin::JointIndex parent = 0;
    for (int i = 0; i < DOF; ++i) {
        Eigen::Matrix3d R;
        R << PLACEMENT[i][0], PLACEMENT[i][1], PLACEMENT[i][2], PLACEMENT[i][4], PLACEMENT[i][5], PLACEMENT[i][6],
            PLACEMENT[i][8], PLACEMENT[i][9], PLACEMENT[i][10];
        const Eigen::Vector3d p(PLACEMENT[i][3], PLACEMENT[i][7], PLACEMENT[i][11]);
        const std::string name = "joint" + std::to_string(i + 1);
        switch (JOINT_TYPE[i]) {
        case 0: parent = model.addJoint(parent, pin::JointModelRX(), pin::SE3(R, p), name); break;
        case 1: parent = model.addJoint(parent, pin::JointModelRY(), pin::SE3(R, p), name); break;
        case 2: parent = model.addJoint(parent, pin::JointModelRZ(), pin::SE3(R, p), name); break;
        default:
            parent = model.addJoint(parent, pin::JointModelRevoluteUnaligned(AXIS[i][0], AXIS[i][1], AXIS[i][2]),
                                    pin::SE3(R, p), name);
        }
        Eigen::Matrix3d I;
        I << INERTIA[i][4], INERTIA[i][5], INERTIA[i][6], INERTIA[i][5], INERTIA[i][7], INERTIA[i][8], INERTIA[i][6],
            INERTIA[i][8], INERTIA[i][9];
        const Eigen::Vector3d c(INERTIA[i][1], INERTIA[i][2], INERTIA[i][3]);
        model.appendBodyToJoint(parent, pin::Inertia(INERTIA[i][0], c, I), pin::SE3::Identity());
        model.armature[i] = ARMATURE[i];
    }
    model.gravity.linear(Eigen::Vector3d(GRAVITY[0], GRAVITY[1], GRAVITY[2]));
    pin::Data data(model);

    std::vector<Eigen::VectorXd> q(NSTATES), qd(NSTATES), qdd(NSTATES), tau(NSTATES);
    for (int k = 0; k < NSTATES; ++k) {
        q[k] = Eigen::Map<const Eigen::VectorXd>(Q[k], DOF);
        qd[k] = Eigen::Map<const Eigen::VectorXd>(QD[k], DOF);
        qdd[k] = Eigen::Map<const Eigen::VectorXd>(QDD[k], DOF);
        tau[k] = Eigen::Map<const Eigen::VectorXd>(TAU_RIGID[k], DOF);  // tau - F(qd): the same qdd as symdyn's
    }

    print_values("rnea", pin::rnea(model, data, q[0], qd[0], qdd[0]));
    pin::crba(model, data, q[0]);
    print_values("crba", symmetric(data.M));
    print_values("computeCoriolisMatrix", pin::computeCoriolisMatrix(model, data, q[0], qd[0]));
    pin::computeRNEADerivatives(model, data, q[0], qd[0], qdd[0]);
    Eigen::MatrixXd dtau(DOF, 2 * DOF);
    dtau << data.dtau_dq, data.dtau_dv;
    print_values("computeRNEADerivatives", dtau);
    pin::computeABADerivatives(model, data, q[0], qd[0], tau[0]);
    Eigen::MatrixXd dqdd(DOF, 3 * DOF);
    dqdd << data.ddq_dq, data.ddq_dv, symmetric(data.Minv);
    print_values("computeABADerivatives", dqdd);

    for (int warm = 0; warm < 2; ++warm) {
        measure("rnea", [&](int k) { pin::rnea(model, data, q[k], qd[k], qdd[k]); }, [&] { return data.tau[0]; });
        measure("crba", [&](int k) { pin::crba(model, data, q[k]); }, [&] { return data.M(0, 0); });
        measure("computeCoriolisMatrix", [&](int k) { pin::computeCoriolisMatrix(model, data, q[k], qd[k]); }, [&] { return data.C(0, 0); });
        measure("computeRNEADerivatives", [&](int k) { pin::computeRNEADerivatives(model, data, q[k], qd[k], qdd[k]); },
                [&] { return data.dtau_dq(0, 0); });
        measure("computeABADerivatives", [&](int k) { pin::computeABADerivatives(model, data, q[k], qd[k], tau[k]); },
                [&] { return data.ddq_dq(0, 0); });
    }
    return bench::sink == 12345.0;
}
