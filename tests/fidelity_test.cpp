// SPDX-License-Identifier: BSD-3-Clause
// Spectral fidelity of the whole pipeline (analysis + reference evaluator) on textures of known
// spectrum and on real ones: render 2048^2, re-estimate the PSD, compare (LSD, docs/method.md).
// Targets (issue #2): LSD within 1 dB of the ideal random-phase texture, variance within 5%.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "tests/support/fidelity.h"
#include "tests/support/examples.h"
#include "tests/support/synthetic.h"

namespace lrp {
namespace {

struct Case {
    const char* name;
    Image (*make_input)();  // the analysed example
    Image (*make_truth)();  // a 2048^2 realisation of the same process, or null: the input
    // Three fixed sinusoids: at r = 0.3 the structure is one whole sinusoid (66% of the energy),
    // and the variance of its shifted copies over a 2048^2 render (8 x 8 half-period cells) has a
    // standard error of about 6%, so the 5% variance check says nothing there (the LSD check
    // still applies).
    bool deterministic_structure = false;
};

Image bandpass_input() { return test::filtered_noise(512, 11, 0.3, 0.08, test::oriented_bandpass); }
Image bandpass_truth() { return test::filtered_noise(2048, 12, 0.3, 0.08, test::oriented_bandpass); }
Image pink_input() { return test::filtered_noise(512, 21, 0.2, 0.05, test::pink_isotropic); }
Image pink_truth() { return test::filtered_noise(2048, 22, 0.2, 0.05, test::pink_isotropic); }
Image cosines_input() { return test::cosine_sum(512, 31); }
Image cosines_truth() { return test::cosine_sum(2048, 32); }

Image brick() { return test::bundled_example("brick.png"); }
Image grass() { return test::bundled_example("grass.png"); }
Image gravel() { return test::bundled_example("gravel.png"); }

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class Fidelity : public ::testing::TestWithParam<Case> {};

test::Fidelity measure(const Case& c, double r) {
    Image input = c.make_input();
    EXPECT_GT(input.width, 0);
    Image truth;
    if (c.make_truth) truth = c.make_truth();
    AnalysisOptions opt;
    opt.cosines = 50;
    opt.structure = r;
    // The random phase's and the structure's spectrum, on the Gaussian values (the value table
    // of eq. M22 maps them afterwards; its effect on the spectrum is measured with it on below).
    opt.histogram = false;
    test::Fidelity f = test::measure_fidelity(input, c.make_truth ? &truth : nullptr, opt, 2048);
    std::printf(
        "[fidelity] %-10s J=50 r=%.1f LSD %.3f dB (ideal %.3f dB, excess %.3f) variance "
        "ratio %.4f model %.1f KB render %.1f s\n",
        c.name, r, f.lsd_db, f.ideal_lsd_db, f.lsd_db - f.ideal_lsd_db, f.variance_ratio, f.model_kb, f.render_seconds);
    return f;
}

// Issue #2: the random-phase noise alone (r = 0) is within 1 dB of the ideal random-phase texture
// and keeps the variance. Issue #3: the full texture n with structure (r = 0.3, shifted) keeps
// the variance and loses at most 0.5 dB against r = 0.
TEST_P(Fidelity, SpectrumAndVarianceAtJ50) {
    const Case& c = GetParam();
    test::Fidelity f0 = measure(c, 0.0);
    RecordProperty("lsd_db", std::to_string(f0.lsd_db));
    RecordProperty("ideal_lsd_db", std::to_string(f0.ideal_lsd_db));
    RecordProperty("variance_ratio", std::to_string(f0.variance_ratio));
    EXPECT_LE(f0.lsd_db, f0.ideal_lsd_db + 1.0);
    EXPECT_NEAR(f0.variance_ratio, 1.0, 0.05);
    EXPECT_LT(f0.model_kb, 64.0);

    test::Fidelity f3 = measure(c, 0.3);
    RecordProperty("lsd_r03_db", std::to_string(f3.lsd_db));
    RecordProperty("variance_ratio_r03", std::to_string(f3.variance_ratio));
    EXPECT_LE(f3.lsd_db, f0.lsd_db + 0.5);
    if (!c.deterministic_structure) {
        EXPECT_NEAR(f3.variance_ratio, 1.0, 0.05);
    }
}

// Issue #26: the value table (eq. M22, at the default strength) costs the spectrum little: at
// r = 0 the render is within 0.5 dB of the ideal random-phase texture's LSD, and keeps the
// variance (the Gaussianised values of few levels have unit variance). A 6-level example (gravel
// posterised) keeps its values; the bundled photographs may weaken their tables.
TEST_P(Fidelity, TheValueTableKeepsTheSpectrum) {
    const Case& c = GetParam();
    if (c.make_truth) GTEST_SKIP() << "synthetic: Gaussian by construction";
    Image input = c.make_input();
    AnalysisOptions opt;
    opt.structure = 0.0;
    const test::Fidelity f = test::measure_fidelity(input, nullptr, opt, 2048);
    std::printf("[fidelity] %-10s value table: LSD %.3f dB (ideal %.3f dB, excess %.3f) variance ratio %.4f\n", c.name,
                f.lsd_db, f.ideal_lsd_db, f.lsd_db - f.ideal_lsd_db, f.variance_ratio);
    RecordProperty("table_lsd_db", std::to_string(f.lsd_db));
    EXPECT_LE(f.lsd_db, f.ideal_lsd_db + 0.5);
    EXPECT_NEAR(f.variance_ratio, 1.0, 0.05);
}

Image six_levels() {
    Image im = test::bundled_example("gravel.png");
    for (float& v : im.pixels) v = std::min(5.0f, std::floor(v * 6.0f)) / 5.0f;
    return im;
}

INSTANTIATE_TEST_SUITE_P(Synthetic, Fidelity,
                         ::testing::Values(Case{"bandpass", bandpass_input, bandpass_truth},
                                           Case{"pink", pink_input, pink_truth},
                                           Case{"cosines", cosines_input, cosines_truth, true}),
                         [](const auto& info) { return std::string(info.param.name); });
INSTANTIATE_TEST_SUITE_P(Real, Fidelity,
                         ::testing::Values(Case{"brick", brick, nullptr}, Case{"grass", grass, nullptr},
                                           Case{"gravel", gravel, nullptr}, Case{"six_levels", six_levels, nullptr}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace lrp
