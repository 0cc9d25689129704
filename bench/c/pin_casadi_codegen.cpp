// Pinocchio's own code generation through CasADi: Pinocchio's algorithms templated on casadi::SX on
// the model of a URDF (pin_model.hpp: pinocchio::urdf::buildModel, the joints off `--keep` locked,
// rotation residues snapped), each wrapped in a casadi::Function (option cse = true) and written
// as C by casadi::CodeGenerator (with_header). Functions, inputs -> outputs (dense, column-major):
//   pin_rnea(q, v, a) -> tau                       rnea
//   pin_crba(q) -> M                               crba, upper triangle mirrored to the lower
//   pin_aba(q, v, tau) -> a                        aba
//   pin_coriolis(q, v) -> C                        computeCoriolisMatrix
//   pin_rnea_derivatives(q, v, a) -> dtau_dq, dtau_dv   computeRNEADerivatives
// A fresh Data per algorithm. Writes OUT/pin_casadi.c and .h, the model as numbers in
// OUT/pin_model.txt (for time_pinocchio.cpp), and prints one line per function:
//   function <name> <instructions> <mul> <add> <div> <fn> <neg> <other>
// counted over the Function's algorithm (OP_MUL, OP_SQ and OP_TWICE as mul; OP_ADD, OP_SUB as add;
// sin, cos, sqrt ... as fn), and "snap <entries> <largest> <smallest kept>".
//
//   pin_casadi_codegen URDF OUT [--keep j1,j2,...] [--tolerance 1e-6] [--no-cse]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include <pinocchio/autodiff/casadi.hpp>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>

#include "pin_model.hpp"

namespace {

using SX = casadi::SX;
using ADModel = pinocchio::ModelTpl<SX>;
using ADData = pinocchio::DataTpl<SX>;
using ADVector = Eigen::Matrix<SX, Eigen::Dynamic, 1>;
using ADMatrix = Eigen::Matrix<SX, Eigen::Dynamic, Eigen::Dynamic>;

ADVector to_eigen(const SX &x)
{
    ADVector out(x.size1());
    for (casadi_int k = 0; k < x.size1(); ++k) {
        out[k] = x(k);
    }
    return out;
}

template <typename Derived>
SX to_sx(const Eigen::MatrixBase<Derived> &x)
{
    SX out = SX::zeros(x.rows(), x.cols());
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
        for (Eigen::Index j = 0; j < x.cols(); ++j) {
            out(i, j) = x(i, j);
        }
    }
    return SX::densify(out);
}

struct Counts {
    casadi_int mul = 0, add = 0, div = 0, fn = 0, neg = 0, other = 0;
};

Counts count(const casadi::Function &f)
{
    Counts c;
    for (casadi_int k = 0; k < f.n_instructions(); ++k) {
        switch (f.instruction_id(k)) {
        case casadi::OP_MUL: case casadi::OP_SQ: case casadi::OP_TWICE: c.mul++; break;
        case casadi::OP_ADD: case casadi::OP_SUB: c.add++; break;
        case casadi::OP_DIV: case casadi::OP_INV: c.div++; break;
        case casadi::OP_NEG: c.neg++; break;
        case casadi::OP_SIN: case casadi::OP_COS: case casadi::OP_TAN: case casadi::OP_SQRT: case casadi::OP_EXP:
        case casadi::OP_LOG: case casadi::OP_ATAN2: case casadi::OP_FABS: case casadi::OP_SIGN: c.fn++; break;
        case casadi::OP_CONST: case casadi::OP_INPUT: case casadi::OP_OUTPUT: case casadi::OP_PARAMETER: break;
        default: c.other++;
        }
    }
    return c;
}

}  // namespace

int main(int argc, char **argv)
{
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s URDF OUT [--keep j1,j2,...] [--tolerance 1e-6] [--no-cse]\n", argv[0]);
        return 2;
    }
    const std::string urdf = argv[1], out = argv[2];
    std::vector<std::string> keep;
    double tolerance = 1e-6;
    bool cse = true;
    for (int i = 3; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--keep" && i + 1 < argc) {
            keep = pin_bench::split(argv[++i]);
        } else if (arg == "--tolerance" && i + 1 < argc) {
            tolerance = std::atof(argv[++i]);
        } else if (arg == "--no-cse") {
            cse = false;
        } else {
            std::fprintf(stderr, "unknown argument %s\n", arg.c_str());
            return 2;
        }
    }
    pin_bench::SnapReport snap;
    const pinocchio::Model model = pin_bench::load_model(urdf, keep, tolerance, snap);
    const int n = model.nv;
    const ADModel ad_model = model.cast<SX>();

    const SX q = SX::sym("q", n), v = SX::sym("v", n), a = SX::sym("a", n), tau = SX::sym("tau", n);
    const ADVector q_ad = to_eigen(q), v_ad = to_eigen(v), a_ad = to_eigen(a), tau_ad = to_eigen(tau);
    std::vector<casadi::Function> functions;
    casadi::Dict options{{"cse", cse}};
    const auto t0 = std::chrono::steady_clock::now();
    {
        ADData data(ad_model);
        pinocchio::rnea(ad_model, data, q_ad, v_ad, a_ad);
        functions.emplace_back("pin_rnea", std::vector<SX>{q, v, a}, std::vector<SX>{to_sx(data.tau)},
                               std::vector<std::string>{"q", "v", "a"}, std::vector<std::string>{"tau"}, options);
    }
    {
        ADData data(ad_model);
        pinocchio::crba(ad_model, data, q_ad);
        ADMatrix M = data.M;
        M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
        functions.emplace_back("pin_crba", std::vector<SX>{q}, std::vector<SX>{to_sx(M)},
                               std::vector<std::string>{"q"}, std::vector<std::string>{"M"}, options);
    }
    {
        ADData data(ad_model);
        pinocchio::aba(ad_model, data, q_ad, v_ad, tau_ad);
        functions.emplace_back("pin_aba", std::vector<SX>{q, v, tau}, std::vector<SX>{to_sx(data.ddq)},
                               std::vector<std::string>{"q", "v", "tau"}, std::vector<std::string>{"a"}, options);
    }
    {
        ADData data(ad_model);
        pinocchio::computeCoriolisMatrix(ad_model, data, q_ad, v_ad);
        functions.emplace_back("pin_coriolis", std::vector<SX>{q, v}, std::vector<SX>{to_sx(data.C)},
                               std::vector<std::string>{"q", "v"}, std::vector<std::string>{"C"}, options);
    }
    {
        ADData data(ad_model);
        pinocchio::computeRNEADerivatives(ad_model, data, q_ad, v_ad, a_ad);
        functions.emplace_back("pin_rnea_derivatives", std::vector<SX>{q, v, a},
                               std::vector<SX>{to_sx(data.dtau_dq), to_sx(data.dtau_dv)},
                               std::vector<std::string>{"q", "v", "a"}, std::vector<std::string>{"dtau_dq", "dtau_dv"},
                               options);
    }
    const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    casadi::CodeGenerator generator("pin_casadi.c", casadi::Dict{{"with_header", true}});
    for (const auto &f : functions) {
        generator.add(f);
    }
    generator.generate(out + "/");
    pin_bench::write_model(model, out + "/pin_model.txt");
    std::printf("snap %d %.3g %.3g\n", snap.entries, snap.largest, snap.smallest_kept);
    std::printf("graphs %.3f\n", build_s);
    for (const auto &f : functions) {
        const Counts c = count(f);
        std::printf("function %s %lld %lld %lld %lld %lld %lld %lld\n", f.name().c_str(), (long long)f.n_instructions(),
                    (long long)c.mul, (long long)c.add, (long long)c.div, (long long)c.fn, (long long)c.neg,
                    (long long)c.other);
    }
    return 0;
}
