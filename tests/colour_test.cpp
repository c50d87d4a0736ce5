// SPDX-License-Identifier: BSD-3-Clause
// Colour by example (issue #4): the principal-variation palette keeps the example's colours, the
// index and coordinate channels keep their spectra, and OCIO conversions are exact.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <array>
#include <unordered_map>

#include <lrp/analysis.h>
#include "src/io/colour_spaces.h"
#include "tests/support/fidelity.h"
#include <lrp/model.h>
#include "src/analysis/palette_fit.h"
#include "src/eval/palette_eval.h"
#include <lrp/engine.h>
#include <lrp/evaluate.h>
#include "src/analysis/spectral_distance.h"
#include "tests/support/synthetic.h"

namespace lrp {
namespace {

// Set of the example's colours in L*a*b*, on a grid of 10-dE cells: the distance to the nearest
// example colour is found among the 27 cells around a query. Colours closer than 0.1 dE are
// stored once (the distances are then exact to 0.1 dE).
class ColourSet {
  public:
    explicit ColourSet(const Image& im) {
        std::unordered_map<long long, char> seen;
        for (size_t i = 0; i < size_t(im.width) * im.height; ++i) {
            float lab[3];
            linear_rgb_to_lab(&im.pixels[3 * i], lab);
            const long long q = (long long)(std::lround(lab[0] * 10) + 2000) * 100000000LL +
                                (long long)(std::lround(lab[1] * 10) + 5000) * 10000LL +
                                (long long)(std::lround(lab[2] * 10) + 5000);
            if (seen.emplace(q, 1).second) cells_[key(lab, 0, 0, 0)].push_back({lab[0], lab[1], lab[2]});
        }
    }
    double nearest(const float lab[3]) const {
        double best = 1e30;
        for (int a = -1; a <= 1; ++a)
            for (int b = -1; b <= 1; ++b)
                for (int c = -1; c <= 1; ++c) {
                    auto it = cells_.find(key(lab, a, b, c));
                    if (it == cells_.end()) continue;
                    for (const auto& p : it->second)
                        best = std::min(best, double(std::hypot(p[0] - lab[0], p[1] - lab[1], p[2] - lab[2])));
                }
        return best;
    }

  private:
    static long long key(const float lab[3], int a, int b, int c) {
        using ll = long long;
        const ll i = ll(std::floor(lab[0] / 10)) + a, j = ll(std::floor(lab[1] / 10)) + b,
                 k = ll(std::floor(lab[2] / 10)) + c;
        return (i + 1000) * 4000000LL + (j + 1000) * 2000LL + (k + 1000);
    }
    std::unordered_map<long long, std::vector<std::array<float, 3>>> cells_;
};

struct ColourScore {
    double unseen = 0;   // share of pixels further than dE76 10 from every example colour
    double mean_de = 0;  // dE76 between the mean colours (in linear RGB, then L*a*b*)
};

ColourScore score(const Image& example, const std::vector<float>& rgb, size_t pixels) {
    ColourSet set(example);
    ColourScore s;
    double m_out[3] = {0, 0, 0}, m_in[3] = {0, 0, 0};
    size_t unseen = 0;
    for (size_t i = 0; i < pixels; ++i) {
        float lab[3];
        linear_rgb_to_lab(&rgb[3 * i], lab);
        unseen += set.nearest(lab) > 10.0;
        for (int c = 0; c < 3; ++c) m_out[c] += rgb[3 * i + c];
    }
    const size_t n_in = size_t(example.width) * example.height;
    for (size_t i = 0; i < n_in; ++i)
        for (int c = 0; c < 3; ++c) m_in[c] += example.pixels[3 * i + c];
    float a[3], b[3], la[3], lb[3];
    for (int c = 0; c < 3; ++c) a[c] = float(m_out[c] / pixels), b[c] = float(m_in[c] / n_in);
    linear_rgb_to_lab(a, la);
    linear_rgb_to_lab(b, lb);
    s.unseen = double(unseen) / double(pixels);
    s.mean_de = std::hypot(la[0] - lb[0], la[1] - lb[1], la[2] - lb[2]);
    return s;
}

std::vector<float> render_rgb(const Model& m, int n) {
    std::vector<float> out(size_t(n) * n * 3);
    View v;
    v.plan = prepare_eval(m, EvalParams{2});
    render_fast(m, v, 0, 0, n, n, out.data());
    return out;
}

// Per-channel random-phase noise of R, G and B (the naive approach the palette replaces):
// three grey analyses put side by side as the channels of one model.
Model naive_rgb_model(const Image& im, double r) {
    Model out;
    for (int c = 0; c < 3; ++c) {
        Image one(im.width, im.height, 1);
        for (size_t i = 0; i < one.pixels.size(); ++i) one.pixels[i] = im.pixels[3 * i + c];
        AnalysisOptions opt;
        opt.structure = r;
        Model m;
        std::string err;
        EXPECT_TRUE(analyze(one, opt, m, err)) << err;
        if (c == 0)
            out = m;
        else
            out.channels.push_back(m.channels[0]);
        out.channels.back().name = std::string(1, "RGB"[c]);
    }
    return out;
}

class PaletteColours : public ::testing::TestWithParam<uint32_t> {};

TEST_P(PaletteColours, NoUnseenColoursAndTheMeanColourKept) {
    const Image example = test::palette_texture(256, GetParam());
    const int n = 512;
    for (double r : {0.0, 0.3}) {
        AnalysisOptions opt;
        opt.structure = r;
        Model m;
        std::string err, note;
        ASSERT_TRUE(analyze(example, opt, m, err, &note)) << err;
        ASSERT_TRUE(m.palette.present());
        ASSERT_EQ(m.output_channels(), 3u);
        const ColourScore ours = score(example, render_rgb(m, n), size_t(n) * n);
        const ColourScore naive = score(example, render_rgb(naive_rgb_model(example, r), n), size_t(n) * n);
        std::printf(
            "[colour] seed %u r=%.1f K=%zu: palette unseen %.2f%% mean dE %.2f | naive RGB "
            "unseen %.2f%% mean dE %.2f\n",
            GetParam(), r, m.palette.size(), 100 * ours.unseen, ours.mean_de, 100 * naive.unseen, naive.mean_de);
        EXPECT_LE(ours.unseen, 0.01);
        EXPECT_LE(ours.mean_de, 3.0);
        EXPECT_LT(ours.unseen, naive.unseen);
    }
}

INSTANTIATE_TEST_SUITE_P(Synthetic, PaletteColours, ::testing::Values(1u, 2u));

TEST(PaletteModel, IndexAndCoordinateKeepTheirSpectra) {
    const Image example = test::palette_texture(512, 7);
    AnalysisOptions opt;
    opt.structure = 0.3;
    Model m;
    std::string err;
    ASSERT_TRUE(analyze(example, opt, m, err)) << err;
    PaletteSplit split = split_palette(example, 5);
    gaussianise_coordinate(split, example);  // what the model's v channel describes (eq. M22)
    ASSERT_EQ(m.palette.coordinate.size(), m.palette.size());
    const int n = 2048;
    for (uint32_t c = 0; c < 2; ++c) {
        const std::vector<float>& signal = c == 0 ? split.index : split.variation;
        Image input(512, 512, 1);
        input.pixels = signal;
        // The channel alone: the model with that channel and no palette.
        Model single = m;
        single.palette = Palette{};
        single.channels = {m.channels[c]};
        std::vector<float> out(size_t(n) * n);
        View v;
        v.plan = prepare_eval(single, EvalParams{1});
        render_fast(single, v, 0, 0, n, n, out.data());
        const WelchOptions wo = metric_welch_options(512, 512);
        const auto p_in = welch_psd(signal.data(), 512, 512, wo);
        const double lsd = log_spectral_distance_db(p_in, welch_psd(out.data(), n, n, wo));
        const Image ideal = test::spot_noise(input, n, 3);
        const double lsd_ideal = log_spectral_distance_db(p_in, welch_psd(ideal.pixels.data(), n, n, wo));
        std::printf("[colour] channel %s (J = %zu): LSD %.3f dB, ideal %.3f dB\n", m.channels[c].name.c_str(),
                    m.channels[c].amplitude.size(), lsd, lsd_ideal);
        EXPECT_LE(lsd, lsd_ideal + 1.0);
    }
    // The palette itself costs at most 2 KB of the model file, and its coordinate tables (eq. M22)
    // 4 bytes per knot and about a hundred for their header entries.
    Model untabled = m, without = m;
    untabled.palette.coordinate.clear();
    without.palette = Palette{};
    const double palette_bytes = double(encode_model(untabled).size()) - double(encode_model(without).size());
    const double table_bytes = double(encode_model(m).size()) - double(encode_model(untabled).size());
    std::printf("[colour] palette: %zu colours, %.0f bytes, coordinate tables %.0f bytes\n", m.palette.size(),
                palette_bytes, table_bytes);
    EXPECT_LE(palette_bytes, 2048.0);
    EXPECT_LE(table_bytes, double(m.palette.size()) * (4.0 * kValueTableKnots + 120.0));
}

TEST(PaletteModel, FewerDistinctColoursReduceK) {
    Image im(64, 64, 3);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const bool a = ((x / 8) + (y / 8)) % 2;
            im.at(x, y, 0) = a ? 0.8f : 0.1f;
            im.at(x, y, 1) = a ? 0.2f : 0.4f;
            im.at(x, y, 2) = 0.3f;
        }
    AnalysisOptions opt;
    opt.colors = 5;
    Model m;
    std::string err, note;
    ASSERT_TRUE(analyze(im, opt, m, err, &note)) << err;
    EXPECT_EQ(m.palette.size(), 2u);
    EXPECT_NE(note.find("reduced from 5 to 2"), std::string::npos) << note;
    // Flat colours: v is constant, every rendered pixel is one of the two colours exactly.
    const std::vector<float> out = render_rgb(m, 64);
    for (size_t i = 0; i < out.size() / 3; ++i) {
        const bool first = std::fabs(out[3 * i] - 0.1f) < 1e-6f, second = std::fabs(out[3 * i] - 0.8f) < 1e-6f;
        ASSERT_TRUE(first || second) << i;
    }
    // A grey image stored as RGB stays one channel.
    Image grey = test::filtered_noise(64, 3, 0.4, 0.1, test::oriented_bandpass);
    Image grey_rgb(64, 64, 3);
    for (size_t i = 0; i < grey.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) grey_rgb.pixels[3 * i + c] = grey.pixels[i];
    ASSERT_TRUE(analyze(grey_rgb, AnalysisOptions{}, m, err)) << err;
    EXPECT_EQ(m.output_channels(), 1u);
    AnalysisOptions force;
    force.grey = true;
    ASSERT_TRUE(analyze(test::palette_texture(64, 1), force, m, err)) << err;
    EXPECT_FALSE(m.palette.present());
}

TEST(ColourSpaces, SrgbRoundTripIsExactToAnEighthOfACodeValue) {
    unsetenv("OCIO");
    ColourSpaces cs;
    std::string err;
    ASSERT_TRUE(cs.load(err)) << err;
    EXPECT_EQ(cs.scene_linear(), "linear");
    std::vector<float> v(256 * 3), orig;
    for (int i = 0; i < 256; ++i) v[3 * i] = v[3 * i + 1] = v[3 * i + 2] = i / 255.0f;
    orig = v;
    ASSERT_TRUE(cs.convert(v.data(), 256, 3, 3, "sRGB", "linear", err)) << err;
    for (int i = 0; i < 256; ++i) {
        const double c = i / 255.0;
        const double expect = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
        EXPECT_NEAR(v[3 * i], expect, 2e-6) << i;
    }
    ASSERT_TRUE(cs.convert(v.data(), 256, 3, 3, "linear", "sRGB", err)) << err;
    for (size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(v[i], orig[i], 1.0 / 255.0 / 8.0) << i;
    EXPECT_TRUE(cs.has("sRGB"));
    EXPECT_TRUE(cs.has("lin_srgb"));  // an alias
    EXPECT_FALSE(cs.has("ACEScg"));
    EXPECT_FALSE(cs.convert(v.data(), 1, 3, 3, "sRGB", "nonsense", err));
}

TEST(ColourSpaces, BrokenOcioConfigIsNamed) {
    const std::string bad = ::testing::TempDir() + "broken.ocio";
    FILE* f = std::fopen(bad.c_str(), "w");
    std::fputs("ocio_profile_version: 2\ncolorspaces: [ this is not a config\n", f);
    std::fclose(f);
    setenv("OCIO", bad.c_str(), 1);
    ColourSpaces cs;
    std::string err;
    EXPECT_FALSE(cs.load(err));
    EXPECT_NE(err.find("$OCIO"), std::string::npos) << err;
    EXPECT_NE(err.find("broken.ocio"), std::string::npos) << err;
    EXPECT_EQ(err.find('\n'), std::string::npos);
    setenv("OCIO", (::testing::TempDir() + "missing.ocio").c_str(), 1);
    EXPECT_FALSE(cs.load(err));
    unsetenv("OCIO");
    std::remove(bad.c_str());
}

}  // namespace
}  // namespace lrp
