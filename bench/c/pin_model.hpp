// The Pinocchio model both pin_casadi_codegen.cpp and time_pinocchio.cpp use: the URDF read by
// pinocchio::urdf::buildModel, every joint not named in `keep` locked at its neutral value
// (pinocchio::buildReducedModel; the locked bodies are merged into their parents), and each joint
// placement's rotation entries within `tolerance` of 0, +1 or -1 set to that exact value (the
// URDF's 1.57079632679-like angles leave sin/cos residues such as 4.9e-12, which CasADi's SX would
// otherwise carry as non-zero constants through every product).
//
// write_model / read_model pass that model on as numbers (%.17g, exact): time_pinocchio.cpp is
// compiled with -march=native, and a pinocchio::Model filled by the wheel's libpinocchio_parsers
// (built for plain x86-64, 16-byte Eigen alignment) crashes code built with AVX's 32-byte alignment,
// so the timed harness rebuilds the model header-only (addJoint), as the project's
// bench/c/bench_pinocchio.cpp does. Define PIN_MODEL_NO_URDF to get the reader alone.
#pragma once

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fstream>

#ifndef PIN_MODEL_NO_URDF
#include <pinocchio/parsers/urdf.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/model.hpp>
#endif
#include <pinocchio/multibody.hpp>

namespace pin_bench {

struct SnapReport {
    int entries = 0;         // rotation entries changed
    double largest = 0.0;    // the largest residue removed
    double smallest_kept = INFINITY;  // the smallest |x|, |x -+ 1| left (above the tolerance, not exact)
};

inline std::vector<std::string> split(const std::string &text, char sep = ',')
{
    std::vector<std::string> out;
    std::stringstream stream(text);
    std::string item;
    while (std::getline(stream, item, sep)) {
        if (!item.empty()) {
            out.push_back(item);
        }
    }
    return out;
}

inline double snap_value(double x, double tolerance, SnapReport &report)
{
    for (const double target : {0.0, 1.0, -1.0}) {
        const double residue = std::abs(x - target);
        if (residue == 0.0) {
            return x;
        }
        if (residue <= tolerance) {
            report.entries += 1;
            report.largest = std::max(report.largest, residue);
            return target;
        }
    }
    for (const double target : {0.0, 1.0, -1.0}) {
        report.smallest_kept = std::min(report.smallest_kept, std::abs(x - target));
    }
    return x;
}

#ifndef PIN_MODEL_NO_URDF
// `keep`: joint names in the order the caller expects (empty: every joint of the URDF).
inline pinocchio::Model load_model(const std::string &urdf, const std::vector<std::string> &keep, double tolerance,
                                   SnapReport &report)
{
    pinocchio::Model full;
    pinocchio::urdf::buildModel(urdf, full);
    pinocchio::Model model = full;
    if (!keep.empty()) {
        std::vector<pinocchio::JointIndex> lock;
        for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)full.njoints; ++j) {
            if (std::find(keep.begin(), keep.end(), full.names[j]) == keep.end()) {
                lock.push_back(j);
            }
        }
        if (!lock.empty()) {
            model = pinocchio::buildReducedModel(full, lock, pinocchio::neutral(full));
        }
        if ((size_t)model.njoints != keep.size() + 1) {
            throw std::runtime_error("the URDF lacks some of the joints to keep");
        }
        for (size_t i = 0; i < keep.size(); ++i) {
            if (model.names[i + 1] != keep[i]) {
                throw std::runtime_error("Pinocchio's joint " + std::to_string(i + 1) + " is " + model.names[i + 1] +
                                         ", expected " + keep[i]);
            }
        }
    }
    if (model.nq != model.nv) {
        throw std::runtime_error("nq != nv (a continuous or free joint): the benchmark takes q = angles");
    }
    if (tolerance > 0.0) {
        for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)model.njoints; ++j) {
            Eigen::Matrix3d R = model.jointPlacements[j].rotation();
            for (int r = 0; r < 3; ++r) {
                for (int c = 0; c < 3; ++c) {
                    R(r, c) = snap_value(R(r, c), tolerance, report);
                }
            }
            model.jointPlacements[j].rotation(R);
        }
    }
    return model;
}
#endif

// The joint kinds written: 0-2 revolute X Y Z, 3 revolute unaligned, 4-6 prismatic X Y Z,
// 7 prismatic unaligned (bench/c/bench_pinocchio.cpp's numbering).
inline int joint_kind(const pinocchio::JointModel &joint, Eigen::Vector3d &axis)
{
    const std::string name = joint.shortname();
    const char *kinds[] = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned",
                           "JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"};
    axis.setZero();
    for (int k = 0; k < 8; ++k) {
        if (name == kinds[k]) {
            if (k == 3) {
                axis = boost::get<pinocchio::JointModelRevoluteUnaligned>(joint.toVariant()).axis;
            } else if (k == 7) {
                axis = boost::get<pinocchio::JointModelPrismaticUnaligned>(joint.toVariant()).axis;
            }
            return k;
        }
    }
    throw std::runtime_error("joint kind " + name + " is not handled by pin_model.hpp");
}

// One line per joint: name kind parent axis(3) R(9, row-major) p(3) mass lever(3) I(xx xy xz yy yz zz
// about the centre of mass) armature; then a line "gravity gx gy gz".
inline void write_model(const pinocchio::Model &model, const std::string &path)
{
    FILE *f = std::fopen(path.c_str(), "w");
    if (!f) {
        throw std::runtime_error("cannot write " + path);
    }
    std::fprintf(f, "%d\n", model.njoints - 1);
    for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)model.njoints; ++j) {
        Eigen::Vector3d axis;
        const int kind = joint_kind(model.joints[j], axis);
        std::fprintf(f, "%s %d %d", model.names[j].c_str(), kind, (int)model.parents[j]);
        const auto &X = model.jointPlacements[j];
        const auto &Y = model.inertias[j];
        const Eigen::Matrix3d I = Y.inertia().matrix();
        const double numbers[] = {axis[0], axis[1], axis[2],
                                  X.rotation()(0, 0), X.rotation()(0, 1), X.rotation()(0, 2),
                                  X.rotation()(1, 0), X.rotation()(1, 1), X.rotation()(1, 2),
                                  X.rotation()(2, 0), X.rotation()(2, 1), X.rotation()(2, 2),
                                  X.translation()[0], X.translation()[1], X.translation()[2],
                                  Y.mass(), Y.lever()[0], Y.lever()[1], Y.lever()[2],
                                  I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2),
                                  model.armature[model.joints[j].idx_v()]};
        for (const double x : numbers) {
            std::fprintf(f, " %.17g", x);
        }
        std::fprintf(f, "\n");
    }
    const Eigen::Vector3d g = model.gravity.linear();
    std::fprintf(f, "gravity %.17g %.17g %.17g\n", g[0], g[1], g[2]);
    std::fclose(f);
}

inline pinocchio::Model read_model(const std::string &path)
{
    namespace pin = pinocchio;
    std::ifstream in(path);
    int count = 0;
    if (!(in >> count)) {
        throw std::runtime_error("cannot read " + path);
    }
    pin::Model model;
    for (int i = 0; i < count; ++i) {
        std::string name;
        int kind = 0, parent = 0;
        double x[26];
        in >> name >> kind >> parent;
        for (double &v : x) {
            in >> v;
        }
        if (!in) {
            throw std::runtime_error("malformed " + path);
        }
        const Eigen::Vector3d axis(x[0], x[1], x[2]);
        Eigen::Matrix3d R;
        R << x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11];
        const pin::SE3 X(R, Eigen::Vector3d(x[12], x[13], x[14]));
        pin::JointIndex j = 0;
        switch (kind) {
        case 0: j = model.addJoint(parent, pin::JointModelRX(), X, name); break;
        case 1: j = model.addJoint(parent, pin::JointModelRY(), X, name); break;
        case 2: j = model.addJoint(parent, pin::JointModelRZ(), X, name); break;
        case 3: j = model.addJoint(parent, pin::JointModelRevoluteUnaligned(axis), X, name); break;
        case 4: j = model.addJoint(parent, pin::JointModelPX(), X, name); break;
        case 5: j = model.addJoint(parent, pin::JointModelPY(), X, name); break;
        case 6: j = model.addJoint(parent, pin::JointModelPZ(), X, name); break;
        default: j = model.addJoint(parent, pin::JointModelPrismaticUnaligned(axis), X, name);
        }
        Eigen::Matrix3d I;
        I << x[19], x[20], x[21], x[20], x[22], x[23], x[21], x[23], x[24];
        model.inertias[j] = pin::Inertia(x[15], Eigen::Vector3d(x[16], x[17], x[18]), I);  // exact, not += onto zero
        model.armature[model.joints[j].idx_v()] = x[25];
    }
    std::string word;
    double g[3];
    in >> word >> g[0] >> g[1] >> g[2];
    if (!in || word != "gravity") {
        throw std::runtime_error("malformed gravity line in " + path);
    }
    model.gravity.linear(Eigen::Vector3d(g[0], g[1], g[2]));
    return model;
}

}  // namespace pin_bench
