// Pinocchio's C++ runtime (double, header-only, compiled with the benchmark's flags) on the model
// pin_casadi_codegen.cpp casts to casadi::SX (its pin_model.txt, read by pin_model.hpp): rnea, crba, aba,
// computeCoriolisMatrix, computeRNEADerivatives. The timing scheme and output lines of the
// project's bench/c/bench_timing.hpp (median over ROUNDS rounds of ns per call over NSTATES
// states; compile with -DROUNDS=... -DNSTATES=...). States from a text file: NSTATES rows of
// q, v, a, tau (DOF each). The first NCHECK states' results are printed as "value <name>#<k>",
// matrices row-major (crba mirrored to full, computeRNEADerivatives as [dtau_dq dtau_dv]).
//
//   time_pinocchio MODEL STATES [--check 4]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#define PIN_MODEL_NO_URDF
#include "pin_model.hpp"

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>

#include "bench_timing.hpp"

int main(int argc, char **argv)
{
    namespace pin = pinocchio;
    using bench::measure;
    using bench::print_values;
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s MODEL STATES [--check 4]\n", argv[0]);
        return 2;
    }
    int check = 4;
    for (int i = 3; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--check" && i + 1 < argc) {
            check = std::atoi(argv[++i]);
        } else {
            std::fprintf(stderr, "unknown argument %s\n", arg.c_str());
            return 2;
        }
    }
    const pin::Model model = pin_bench::read_model(argv[1]);
    pin::Data data(model);
    const int n = model.nv;

    std::ifstream file(argv[2]);
    std::vector<Eigen::VectorXd> q(NSTATES, Eigen::VectorXd(n)), v = q, a = q, tau = q;
    for (int k = 0; k < NSTATES; ++k) {
        for (auto *x : {&q[k], &v[k], &a[k], &tau[k]}) {
            for (int i = 0; i < n; ++i) {
                if (!(file >> (*x)[i])) {
                    std::fprintf(stderr, "%s: fewer than %d states of %d joints\n", argv[2], NSTATES, n);
                    return 2;
                }
            }
        }
    }

    Eigen::MatrixXd dtau(n, 2 * n);
    for (int k = 0; k < check && k < NSTATES; ++k) {
        const std::string tag = "#" + std::to_string(k);
        print_values(("rnea" + tag).c_str(), pin::rnea(model, data, q[k], v[k], a[k]));
        pin::crba(model, data, q[k]);
        data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
        print_values(("crba" + tag).c_str(), data.M);
        print_values(("aba" + tag).c_str(), pin::aba(model, data, q[k], v[k], tau[k]));
        print_values(("computeCoriolisMatrix" + tag).c_str(), pin::computeCoriolisMatrix(model, data, q[k], v[k]));
        pin::computeRNEADerivatives(model, data, q[k], v[k], a[k]);
        dtau << data.dtau_dq, data.dtau_dv;
        print_values(("computeRNEADerivatives" + tag).c_str(), dtau);
    }
    for (int warm = 0; warm < 2; ++warm) {  // the second pass's lines win (bench_c.run_harness)
        measure("rnea", [&](int k) { pin::rnea(model, data, q[k], v[k], a[k]); }, [&] { return data.tau[0]; });
        measure("crba", [&](int k) { pin::crba(model, data, q[k]); }, [&] { return data.M(0, 0); });
        measure("aba", [&](int k) { pin::aba(model, data, q[k], v[k], tau[k]); }, [&] { return data.ddq[0]; });
        measure("computeCoriolisMatrix", [&](int k) { pin::computeCoriolisMatrix(model, data, q[k], v[k]); },
                [&] { return data.C(0, 0); });
        measure("computeRNEADerivatives", [&](int k) { pin::computeRNEADerivatives(model, data, q[k], v[k], a[k]); },
                [&] { return data.dtau_dq(0, 0); });
    }
    return bench::sink == 12345.0;
}
