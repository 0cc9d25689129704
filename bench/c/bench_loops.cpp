// Timing harness for Pinocchio's constraintDynamics (with initConstraintDynamics once) on the model
// bench/bench_loops.py writes into bench_loops_config.h (build_model: its joints, placements and
// inertias; build_constraints: its RigidConstraintModels), on the same states as bench_loops.c.
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/multibody.hpp>

#include "bench_loops_config.h"
#include "bench_timing.hpp"

int main()
{
    using namespace pinocchio;
    Model model;
    build_model(model);
    Data data(model);
    std::vector<RigidConstraintModel, Eigen::aligned_allocator<RigidConstraintModel>> constraints;
    build_constraints(model, constraints);
    std::vector<RigidConstraintData, Eigen::aligned_allocator<RigidConstraintData>> datas;
    for (const auto &c : constraints) datas.push_back(RigidConstraintData(c));
    initConstraintDynamics(model, data, constraints, datas);
    ProximalSettings settings(PROX_ACCURACY, PROX_MU, PROX_ITERATIONS);
    std::vector<Eigen::VectorXd> q(NSTATES), v(NSTATES), tau(NSTATES);
    for (int k = 0; k < NSTATES; ++k) {
        q[k] = Eigen::Map<const Eigen::VectorXd>(Q[k], NQ);
        v[k] = Eigen::Map<const Eigen::VectorXd>(QD[k], DOF);
        tau[k] = Eigen::Map<const Eigen::VectorXd>(TAU[k], DOF);
    }
    constraintDynamics(model, data, q[0], v[0], tau[0], constraints, datas, settings);
    bench::print_values("qdd", data.ddq);
    for (int warm = 0; warm < 2; ++warm) {
        bench::measure("constraintDynamics",
                       [&](int k) { constraintDynamics(model, data, q[k], v[k], tau[k], constraints, datas, settings); },
                       [&]() { return data.ddq[0]; });
    }
    return 0;
}
