// Timing harness for Pinocchio's C++ algorithms on the robot of bench_config.h (written by
// bench/bench_c.py from the Pinocchio model of the same robot): rnea, crba, nonLinearEffects,
// computeCoriolisMatrix, computeGeneralizedGravity, aba, computeJointTorqueRegressor (n x 10n,
// per body m, mc_x, mc_y, mc_z, Ixx, Ixy, Iyy, Ixz, Iyz, Izz about the joint frame), and for the
// frame "tool" (TOOL of bench_config.h on the last joint): its placement (forwardKinematics +
// updateFramePlacement), computeFrameJacobian in LOCAL_WORLD_ALIGNED and LOCAL, and the classical
// acceleration at qdd = 0 (forwardKinematics to second order + updateFramePlacement +
// getFrameClassicalAcceleration). Same states and the same timing scheme as bench_symdyn.c
// (median over ROUNDS rounds of ns per call over NSTATES states). Each joint is of the kind
// JOINT_KIND names (an axis-aligned revolute or prismatic joint as Pinocchio's URDF parser makes it,
// an unaligned one on AXIS, or the free-flyer of a floating base); with FLOATING_BASE, q holds NQ
// coordinates and only rnea, crba, nonLinearEffects, computeGeneralizedGravity and aba are run.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/regressor.hpp>

#include "bench_config.h"
#include "bench_timing.hpp"

namespace {

using bench::measure;
using bench::print_values;

// one joint of JOINT_KIND's numbering: 0-2 revolute X Y Z, 3 revolute on `axis`, 4-6 prismatic X Y Z,
// 7 prismatic on `axis`, 8 free-flyer
pinocchio::JointIndex add_joint(pinocchio::Model &model, int parent, int kind, const double *axis, const pinocchio::SE3 &X,
                                const std::string &name)
{
    namespace pin = pinocchio;
    const Eigen::Vector3d u(axis[0], axis[1], axis[2]);
    switch (kind) {
    case 0: return model.addJoint(parent, pin::JointModelRX(), X, name);
    case 1: return model.addJoint(parent, pin::JointModelRY(), X, name);
    case 2: return model.addJoint(parent, pin::JointModelRZ(), X, name);
    case 3: return model.addJoint(parent, pin::JointModelRevoluteUnaligned(u), X, name);
    case 4: return model.addJoint(parent, pin::JointModelPX(), X, name);
    case 5: return model.addJoint(parent, pin::JointModelPY(), X, name);
    case 6: return model.addJoint(parent, pin::JointModelPZ(), X, name);
    case 7: return model.addJoint(parent, pin::JointModelPrismaticUnaligned(u), X, name);
    default: return model.addJoint(parent, pin::JointModelFreeFlyer(), X, name);
    }
}


}  // namespace

int main()
{
    namespace pin = pinocchio;
    pin::Model model;
    for (int i = 0; i < NJOINTS; ++i) {
        Eigen::Matrix3d R;
        R << PLACEMENT[i][0], PLACEMENT[i][1], PLACEMENT[i][2], PLACEMENT[i][4], PLACEMENT[i][5], PLACEMENT[i][6],
            PLACEMENT[i][8], PLACEMENT[i][9], PLACEMENT[i][10];
        const Eigen::Vector3d p(PLACEMENT[i][3], PLACEMENT[i][7], PLACEMENT[i][11]);
        const pin::JointIndex joint = add_joint(model, PARENT[i], JOINT_KIND[i], AXIS[i], pin::SE3(R, p), "joint" + std::to_string(i + 1));
        Eigen::Matrix3d I;
        I << INERTIA[i][4], INERTIA[i][5], INERTIA[i][6], INERTIA[i][5], INERTIA[i][7], INERTIA[i][8], INERTIA[i][6],
            INERTIA[i][8], INERTIA[i][9];
        const Eigen::Vector3d c(INERTIA[i][1], INERTIA[i][2], INERTIA[i][3]);
        model.appendBodyToJoint(joint, pin::Inertia(INERTIA[i][0], c, I), pin::SE3::Identity());
    }
    for (int i = 0; i < DOF; ++i) {
        model.armature[i] = ARMATURE[i];
    }
    model.gravity.linear(Eigen::Vector3d(GRAVITY[0], GRAVITY[1], GRAVITY[2]));
    Eigen::Matrix3d R_tool;
    R_tool << TOOL[0], TOOL[1], TOOL[2], TOOL[4], TOOL[5], TOOL[6], TOOL[8], TOOL[9], TOOL[10];
    const pin::FrameIndex tool = model.addFrame(pin::Frame("tool", TOOL_JOINT, 0,
        pin::SE3(R_tool, Eigen::Vector3d(TOOL[3], TOOL[7], TOOL[11])), pin::OP_FRAME));
    pin::Data data(model);
    pin::Data::Matrix6x J(6, DOF), J_local(6, DOF);
    J.setZero();
    J_local.setZero();
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(DOF);
    Eigen::Matrix<double, 6, 1> a_tool;

    std::vector<Eigen::VectorXd> q(NSTATES), qd(NSTATES), qdd(NSTATES), tau(NSTATES);
    for (int k = 0; k < NSTATES; ++k) {
        q[k] = Eigen::Map<const Eigen::VectorXd>(Q[k], NQ);
        qd[k] = Eigen::Map<const Eigen::VectorXd>(QD[k], DOF);
        qdd[k] = Eigen::Map<const Eigen::VectorXd>(QDD[k], DOF);
        tau[k] = Eigen::Map<const Eigen::VectorXd>(TAU[k], DOF);
    }

    print_values("rnea", pin::rnea(model, data, q[0], qd[0], qdd[0]));
    pin::crba(model, data, q[0]);
    data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
    print_values("crba", data.M);
#ifdef FLOATING_BASE
    print_values("nonLinearEffects", pin::nonLinearEffects(model, data, q[0], qd[0]));
    print_values("computeGeneralizedGravity", pin::computeGeneralizedGravity(model, data, q[0]));
    print_values("aba", pin::aba(model, data, q[0], qd[0], tau[0]));
    for (int warm = 0; warm < 2; ++warm) {
        measure("rnea", [&](int k) { pin::rnea(model, data, q[k], qd[k], qdd[k]); }, [&] { return data.tau[0]; });
        measure("crba", [&](int k) { pin::crba(model, data, q[k]); }, [&] { return data.M(0, 0); });
        measure("nonLinearEffects", [&](int k) { pin::nonLinearEffects(model, data, q[k], qd[k]); }, [&] { return data.nle[0]; });
        measure("computeGeneralizedGravity", [&](int k) { pin::computeGeneralizedGravity(model, data, q[k]); }, [&] { return data.g[0]; });
        measure("aba", [&](int k) { pin::aba(model, data, q[k], qd[k], tau[k]); }, [&] { return data.ddq[0]; });
    }
    (void)J, (void)J_local, (void)a_tool, (void)tool, (void)zero;
#else
    print_values("computeCoriolisMatrix", pin::computeCoriolisMatrix(model, data, q[0], qd[0]));
    print_values("aba", pin::aba(model, data, q[0], qd[0], tau[0]));
    print_values("computeJointTorqueRegressor", pin::computeJointTorqueRegressor(model, data, q[0], qd[0], qdd[0]));
    pin::forwardKinematics(model, data, q[0]);
    print_values("framePlacement", pin::updateFramePlacement(model, data, tool).toHomogeneousMatrix());
    pin::computeFrameJacobian(model, data, q[0], tool, pin::LOCAL_WORLD_ALIGNED, J);
    print_values("computeFrameJacobian", J);
    pin::computeFrameJacobian(model, data, q[0], tool, pin::LOCAL, J_local);
    print_values("computeFrameJacobianLocal", J_local);
    pin::forwardKinematics(model, data, q[0], qd[0], zero);
    pin::updateFramePlacement(model, data, tool);
    print_values("frameClassicalAcceleration", pin::getFrameClassicalAcceleration(model, data, tool, pin::LOCAL_WORLD_ALIGNED).toVector());

    for (int warm = 0; warm < 2; ++warm) {
        measure("rnea", [&](int k) { pin::rnea(model, data, q[k], qd[k], qdd[k]); }, [&] { return data.tau[0]; });
        measure("crba", [&](int k) { pin::crba(model, data, q[k]); }, [&] { return data.M(0, 0); });
        measure("nonLinearEffects", [&](int k) { pin::nonLinearEffects(model, data, q[k], qd[k]); }, [&] { return data.nle[0]; });
        measure("computeCoriolisMatrix", [&](int k) { pin::computeCoriolisMatrix(model, data, q[k], qd[k]); }, [&] { return data.C(0, 0); });
        measure("computeGeneralizedGravity", [&](int k) { pin::computeGeneralizedGravity(model, data, q[k]); }, [&] { return data.g[0]; });
        measure("aba", [&](int k) { pin::aba(model, data, q[k], qd[k], tau[k]); }, [&] { return data.ddq[0]; });
        measure("computeJointTorqueRegressor", [&](int k) { pin::computeJointTorqueRegressor(model, data, q[k], qd[k], qdd[k]); },
                [&] { return data.jointTorqueRegressor(0, 0); });
        measure("framePlacement", [&](int k) { pin::forwardKinematics(model, data, q[k]); pin::updateFramePlacement(model, data, tool); },
                [&] { return data.oMf[tool].translation()[0]; });
        measure("computeFrameJacobian", [&](int k) { pin::computeFrameJacobian(model, data, q[k], tool, pin::LOCAL_WORLD_ALIGNED, J); },
                [&] { return J(0, 0); });
        measure("computeFrameJacobianLocal", [&](int k) { pin::computeFrameJacobian(model, data, q[k], tool, pin::LOCAL, J_local); },
                [&] { return J_local(0, 0); });
        measure("frameClassicalAcceleration", [&](int k) {
                pin::forwardKinematics(model, data, q[k], qd[k], zero);
                pin::updateFramePlacement(model, data, tool);
                a_tool = pin::getFrameClassicalAcceleration(model, data, tool, pin::LOCAL_WORLD_ALIGNED).toVector(); },
                [&] { return a_tool[0]; });
    }
#endif
    return bench::sink == 12345.0;
}
