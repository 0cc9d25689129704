// The timing scheme and value printing the C++ harnesses share (bench_pinocchio.cpp,
// bench_derivatives.cpp): the median over ROUNDS rounds of ns per call over NSTATES states, and
// "value <label> <numbers>" lines; include after bench_config.h.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include <Eigen/Core>

namespace bench {

inline volatile double sink;

inline double now_ns()
{
    return std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

template <typename Call, typename Out>
inline void measure(const char *label, Call call, Out out)
{
    std::vector<double> samples(ROUNDS);
    double acc = 0.0;
    for (int r = 0; r < ROUNDS; ++r) {
        const double t0 = now_ns();
        for (int k = 0; k < NSTATES; ++k) {
            call(k);
            acc += out();
        }
        samples[r] = (now_ns() - t0) / NSTATES;
    }
    sink = sink + acc;
    std::nth_element(samples.begin(), samples.begin() + ROUNDS / 2, samples.end());
    std::printf("time %s %.2f\n", label, samples[ROUNDS / 2]);
}

inline void print_values(const char *label, const Eigen::MatrixXd &x)
{
    std::printf("value %s", label);
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
        for (Eigen::Index j = 0; j < x.cols(); ++j) {
            std::printf(" %.17g", x(i, j));
        }
    }
    std::printf("\n");
}

}  // namespace bench
