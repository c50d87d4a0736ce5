// SPDX-License-Identifier: BSD-3-Clause
// Comparing an evaluator's outputs with the stored golden vectors (golden.h), with the
// tolerances each engine states.
#pragma once

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "golden.h"

namespace lrp::test {

// The stored file of golden model `name` and its model, read from `dir`.
inline void load_golden(const std::string& dir, const std::string& name, Model& model, GoldenFile& file) {
    std::string err;
    ASSERT_TRUE(read_model(dir + "/" + name + ".lrp", model, err)) << err;
    std::ifstream in(dir + "/" + name + ".csv");
    std::stringstream s;
    s << in.rdbuf();
    ASSERT_TRUE(parse_golden(s.str(), file, err)) << name << ": " << err;
    ASSERT_EQ(file.model_id, model_identity(model))
        << name << ".lrp is not the model its golden vectors were written for";
    ASSERT_GE(file.points.size(), 1000u);
}

// `got` against the stored points: output values within value_tol * sigma (the largest channel
// standard deviation), heights within value_tol * sigma of channel 0, gradients within
// gradient_tol * their RMS. Colour outputs may flip to the neighbouring palette colour where the
// index sits within float noise of a threshold: at most `flips` of them, counted apart.
inline void expect_golden(const char* what, const std::string& name, const Model& m, const GoldenFile& f,
                          const std::vector<GoldenPoint>& got, double value_tol, double gradient_tol, double flips) {
    double sigma = 0;
    for (const Channel& ch : m.channels) sigma = std::max(sigma, std::sqrt(double(ch.variance)));
    const double sigma0 = std::sqrt(double(m.channels[0].variance));
    double g2 = 0;
    for (const GoldenPoint& p : f.points) g2 += double(p.height.dx) * p.height.dx + double(p.height.dy) * p.height.dy;
    const double gradient_rms = std::sqrt(g2 / (2.0 * f.points.size()));
    double worst = 0, worst_height = 0, worst_gradient = 0, at_gradient = 0;
    size_t worst_at = 0;
    size_t exact = 0, values = 0, flipped = 0;
    for (size_t i = 0; i < f.points.size(); ++i) {
        const GoldenPoint &a = f.points[i], &b = got[i];
        double d = 0;
        for (size_t k = 0; k < a.out.size(); ++k, ++values) {
            exact += a.out[k] == b.out[k];
            d = std::max(d, double(std::fabs(a.out[k] - b.out[k])));
        }
        if (m.palette.present() && d > 1e-2)
            ++flipped;
        else
            worst = std::max(worst, d);
        worst_height = std::max(worst_height, double(std::fabs(a.height.height - b.height.height)));
        const double dg = std::max(double(std::fabs(a.height.dx - b.height.dx)), double(std::fabs(a.height.dy - b.height.dy)));
        if (dg > worst_gradient)
            worst_gradient = dg, worst_at = i, at_gradient = std::hypot(double(a.height.dx), double(a.height.dy));
    }
    std::printf("[golden] %s %-20s %zu points: %zu of %zu values bit-exact; max |value| %.3g (tol %.3g), "
                "height %.3g (tol %.3g), gradient %.3g (tol %.3g), colour flips %zu\n",
                what, name.c_str(), f.points.size(), exact, values, worst, value_tol * sigma, worst_height,
                value_tol * sigma0, worst_gradient, gradient_tol * gradient_rms, flipped);
    if (worst_gradient > gradient_tol * gradient_rms)
        std::printf("[golden] worst gradient at point %zu (layer %d, footprint %g, turbulence %g): |gradient| %.3g\n",
                    worst_at, int(f.points[worst_at].layer), double(f.points[worst_at].footprint),
                    double(f.points[worst_at].turbulence), at_gradient);
    EXPECT_LE(worst, value_tol * sigma) << name;
    EXPECT_LE(worst_height, value_tol * sigma0) << name;
    EXPECT_LE(worst_gradient, gradient_tol * gradient_rms) << name;
    EXPECT_LE(double(flipped), flips * double(f.points.size())) << name;
}

}  // namespace lrp::test
