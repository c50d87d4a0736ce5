// SPDX-License-Identifier: BSD-3-Clause
// Comparing an evaluator's outputs with the stored golden vectors (golden.h), with the
// tolerances each engine states.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "src/eval/value_table.h"
#include "tests/support/golden.h"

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

// The contract through a steep value table (docs/changing-the-method.md, "The contract"): the
// engines agree on the Gaussian value z within value_tol sigma_z and on its gradient within
// gradient_tol of its RMS; a grey model's table T maps them to T(z) and T'(z) grad z, so where the
// reference has z_r and grad z_r the outputs may differ by up to
//   |dv| <= S1 d,   |dg| <= S2 d |grad z_r| + S1 d_g + S2 d d_g,
// S1 and S2 the largest |T'| and |T''| within d of z_r, d = value_tol sigma_z, d_g = gradient_tol
// RMS(grad z) (T'' from the slopes at 65 points across [z_r - 2d, z_r + 2d] and at the knots there).
// Where the table is gentle this is below the plain tolerance, which then applies.
struct TableBound {
    double value = 0, gradient = 0;
};
// The bound at one point: table `t` (null: none, bound 0) at the reference's z and |grad z|,
// d and d_g as above.
inline TableBound table_bound(const ValueTable* t, double z, double grad_z, double d, double d_g) {
    TableBound b;
    if (!t) return b;
    const ValueLookup l = value_lookup(*t);
    std::vector<double> at;
    for (int k = 0; k <= 64; ++k) at.push_back(z - 2 * d + 4 * d * k / 64.0);
    for (int32_t k = 0; k <= l.last; ++k) {
        const double knot = l.z_lo + k / double(l.inv_step);
        if (std::fabs(knot - z) < 2 * d) at.push_back(knot);
    }
    std::sort(at.begin(), at.end());
    double s1 = 0, s2 = 0, previous = 0;
    for (size_t k = 0; k < at.size(); ++k) {
        float slope;
        table_value(l, float(at[k]), &slope);
        s1 = std::max(s1, double(std::fabs(slope)));
        if (k > 0 && at[k] > at[k - 1]) s2 = std::max(s2, std::fabs(slope - previous) / (at[k] - at[k - 1]));
        previous = slope;
    }
    b.value = s1 * d;
    b.gradient = s2 * d * grad_z + s1 * d_g + s2 * d * d_g;
    return b;
}
// Whether the bound applies: a grey model whose output goes through a value table.
inline bool has_output_table(const Model& m) {
    return !m.palette.present() && !m.channels.empty() && m.channels[0].histogram.present();
}

struct TableBounds {
    std::vector<double> value, gradient;  // per point; empty without a table
};
inline TableBounds table_bounds(const Model& m, const GoldenFile& f, double value_tol, double gradient_tol) {
    TableBounds b;
    if (!has_output_table(m)) return b;
    PlanCache plans(m);
    const double delta = value_tol * std::sqrt(double(m.channels[0].variance));
    std::vector<float> z(f.points.size()), gz(f.points.size());
    double g2 = 0;
    for (size_t i = 0; i < f.points.size(); ++i) {
        float g[2];
        z[i] = evaluate_channel(m, plans.get(f.seed, f.points[i]), 0, f.points[i].x, f.points[i].y, g);
        gz[i] = std::hypot(g[0], g[1]);
        g2 += double(g[0]) * g[0] + double(g[1]) * g[1];
    }
    const double delta_g = gradient_tol * std::sqrt(g2 / (2.0 * f.points.size()));
    for (size_t i = 0; i < f.points.size(); ++i) {
        const TableBound t =
            table_bound(output_table(m, plans.get(f.seed, f.points[i]), 0), z[i], gz[i], delta, delta_g);
        b.value.push_back(t.value);
        b.gradient.push_back(t.gradient);
    }
    return b;
}

// The unit of the contract's value tolerance for renders: the standard deviation of the
// largest output channel of the reference's side x side render at the origin (all layers, no
// turbulence); and the height's (a colour model's index channel, else the same).
struct TextureSigma {
    double value = 0, height = 0;
};
inline TextureSigma texture_sigma(const Model& m, int side) {
    View v;
    v.plan = prepare_eval(m, EvalParams{m.seed, Layer::All, 0.0f, {}});
    const uint32_t nc = m.output_channels();
    std::vector<float> ref(size_t(side) * side * nc);
    render_reference(m, v, 0, 0, side, side, ref.data());
    TextureSigma t;
    for (uint32_t c = 0; c < nc; ++c) {
        double s = 0, s2 = 0;
        for (size_t i = c; i < ref.size(); i += nc) s += ref[i], s2 += double(ref[i]) * ref[i];
        const double n = double(ref.size() / nc);
        t.value = std::max(t.value, std::sqrt(std::max(0.0, s2 / n - (s / n) * (s / n))));
    }
    t.height = m.palette.present() ? std::sqrt(double(m.channels[0].variance)) : t.value;
    return t;
}

// The views of the render parity tests (Contract, GpuRenders): 3 origins (near the origin, at
// (12345, 678), and 3.1e6 away) x every layer x 1, 4, 16 and 64 texture units per pixel, each
// prepared under its pixel's footprint with turbulence sigma_t, height and gradient AOVs on.
inline std::vector<View> contract_views(const Model& m, float sigma_t) {
    constexpr double kOrigins[3][2] = {{1234.25, -567.5}, {12345.0, 678.0}, {-3.1e6 + 0.125, 2.7e6}};
    std::vector<View> views;
    for (const auto& origin : kOrigins)
        for (Layer layer : {Layer::Noise, Layer::Structure, Layer::StructureShift, Layer::All})
            for (double scale : {1.0, 4.0, 16.0, 64.0}) {
                View v;
                v.origin_x = origin[0], v.origin_y = origin[1];
                v.scale_x = v.scale_y = scale;
                v.plan = prepare_eval(m, EvalParams{m.seed, layer, sigma_t, pixel_footprint(scale, scale)});
                v.aovs.height = v.aovs.gradient = true;
                views.push_back(std::move(v));
            }
    return views;
}

// `got` against the stored points: output values within value_tol * sigma (the largest channel
// standard deviation), heights within value_tol * sigma of channel 0, gradients within
// gradient_tol * their RMS, or where a grey model's value table is steeper the bound it implies
// (table_bounds()). Colour outputs may flip to the neighbouring palette colour where the
// index sits within float noise of a threshold: at most `flips` of them, counted apart.
inline void expect_golden(const char* what, const std::string& name, const Model& m, const GoldenFile& f,
                          const std::vector<GoldenPoint>& got, double value_tol, double gradient_tol, double flips) {
    double sigma = 0;
    for (const Channel& ch : m.channels) sigma = std::max(sigma, std::sqrt(double(ch.variance)));
    const double sigma0 = std::sqrt(double(m.channels[0].variance));
    double g2 = 0;
    for (const GoldenPoint& p : f.points) g2 += double(p.height.dx) * p.height.dx + double(p.height.dy) * p.height.dy;
    const double gradient_rms = std::sqrt(g2 / (2.0 * f.points.size()));
    const TableBounds bounds = table_bounds(m, f, value_tol, gradient_tol);
    // The worst ratios of a difference to its point's tolerance (<= 1 passes).
    double worst = 0, worst_height = 0, worst_gradient = 0, at_gradient = 0;
    double value_ratio = 0, height_ratio = 0, gradient_ratio = 0;
    size_t worst_at = 0, derived = 0;
    size_t exact = 0, values = 0, flipped = 0;
    for (size_t i = 0; i < f.points.size(); ++i) {
        const GoldenPoint &a = f.points[i], &b = got[i];
        const double vtol = std::max(value_tol * sigma, bounds.value.empty() ? 0.0 : bounds.value[i]);
        const double htol = std::max(value_tol * sigma0, bounds.value.empty() ? 0.0 : bounds.value[i]);
        const double gtol = std::max(gradient_tol * gradient_rms, bounds.gradient.empty() ? 0.0 : bounds.gradient[i]);
        derived += gtol > gradient_tol * gradient_rms || vtol > value_tol * sigma;
        double d = 0;
        for (size_t k = 0; k < a.out.size(); ++k, ++values) {
            exact += a.out[k] == b.out[k];
            d = std::max(d, double(std::fabs(a.out[k] - b.out[k])));
        }
        if (m.palette.present() && d > 1e-2) {
            ++flipped;
        } else {
            worst = std::max(worst, d);
            value_ratio = std::max(value_ratio, d / vtol);
        }
        const double dh = std::fabs(a.height.height - b.height.height);
        worst_height = std::max(worst_height, dh);
        height_ratio = std::max(height_ratio, dh / htol);
        const double dg =
            std::max(double(std::fabs(a.height.dx - b.height.dx)), double(std::fabs(a.height.dy - b.height.dy)));
        worst_gradient = std::max(worst_gradient, dg);
        if (dg / gtol > gradient_ratio)
            gradient_ratio = dg / gtol, worst_at = i,
            at_gradient = std::hypot(double(a.height.dx), double(a.height.dy));
    }
    std::printf(
        "[golden] %s %-20s %zu points: %zu of %zu values bit-exact; max |value| %.3g (tol %.3g), "
        "height %.3g (tol %.3g), gradient %.3g (tol %.3g), colour flips %zu\n",
        what, name.c_str(), f.points.size(), exact, values, worst, value_tol * sigma, worst_height, value_tol * sigma0,
        worst_gradient, gradient_tol * gradient_rms, flipped);
    if (!bounds.value.empty())
        std::printf(
            "[golden] %s %-20s the value table's bound (table_bounds) is the wider at %zu points; worst "
            "share of a point's tolerance: values %.3g, heights %.3g, gradients %.3g\n",
            what, name.c_str(), derived, value_ratio, height_ratio, gradient_ratio);
    if (gradient_ratio > 1)
        std::printf("[golden] worst gradient at point %zu (layer %d, footprint %g, turbulence %g): |gradient| %.3g\n",
                    worst_at, int(f.points[worst_at].layer), double(f.points[worst_at].footprint),
                    double(f.points[worst_at].turbulence), at_gradient);
    EXPECT_LE(value_ratio, 1.0) << name << ": a value beyond its tolerance";
    EXPECT_LE(height_ratio, 1.0) << name << ": a height beyond its tolerance";
    EXPECT_LE(gradient_ratio, 1.0) << name << ": a gradient beyond its tolerance";
    EXPECT_LE(double(flipped), flips * double(f.points.size())) << name;
}

}  // namespace lrp::test
