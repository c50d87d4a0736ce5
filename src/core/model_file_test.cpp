// SPDX-License-Identifier: BSD-3-Clause
#include <lrp/model.h>

#include <gtest/gtest.h>

#include <limits>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <lrp/analysis.h>
#include <lrp/evaluate.h>
#include "synthetic.h"

namespace lrp {
namespace {

Model example_model() {
    Image im = test::filtered_noise(128, 5, 0.4, 0.1, test::oriented_bandpass);
    Model m;
    std::string err;
    AnalysisOptions opt;
    opt.source = "bandpass";
    EXPECT_TRUE(analyze(im, opt, m, err)) << err;
    return m;
}

std::string decode_error(const std::string& bytes) {
    Model m;
    std::string err;
    EXPECT_FALSE(decode_model(bytes, m, err));
    return err;
}

TEST(ModelIo, RoundTripIsExact) {
    Model a = example_model();
    std::string bytes = encode_model(a);
    Model b;
    std::string err;
    ASSERT_TRUE(decode_model(bytes, b, err)) << err;
    EXPECT_EQ(encode_model(b), bytes);
    ASSERT_EQ(a.channels.size(), b.channels.size());
    EXPECT_EQ(a.channels[0].frequency, b.channels[0].frequency);
    EXPECT_EQ(a.channels[0].amplitude, b.channels[0].amplitude);
    for (int i = 0; i < 200; ++i) {
        double x = i * 13.7 - 900.0, y = i * 5.3 + 11.0;
        EXPECT_EQ(evaluate_channel(a, prepare_eval(a, EvalParams{3}), 0, x, y),
                  evaluate_channel(b, prepare_eval(b, EvalParams{3}), 0, x, y));
    }
}

TEST(ModelIo, J50ModelIsTensOfKilobytes) {
    size_t bytes = encode_model(example_model()).size();
    EXPECT_LT(bytes, 64u * 1024u);
    EXPECT_GT(bytes, 1024u);
}

TEST(ModelIo, EveryTruncationIsRejected) {
    std::string bytes = encode_model(example_model());
    EXPECT_EQ(decode_error(""), "empty file");
    for (size_t len = 1; len < bytes.size(); len += (len < 64 ? 1 : 97)) {
        std::string err = decode_error(bytes.substr(0, len));
        EXPECT_TRUE(err.find("truncated") != std::string::npos ||
                    err.find("magic") != std::string::npos)
            << len << ": " << err;
    }
    EXPECT_NE(decode_error(bytes + "x").find("trailing"), std::string::npos);
}

TEST(ModelIo, CorruptionVersionAndMagicAreNamed) {
    std::string bytes = encode_model(example_model());
    for (size_t at : {size_t(30), bytes.size() / 2, bytes.size() - 1}) {
        std::string bad = bytes;
        bad[at] ^= 0x10;
        EXPECT_NE(decode_error(bad).find("checksum"), std::string::npos) << at;
    }
    std::string v2 = bytes;
    v2[8] = 2;
    EXPECT_NE(decode_error(v2).find("version 2"), std::string::npos);
    std::string magic = bytes;
    magic[0] = 'X';
    EXPECT_NE(decode_error(magic).find("magic"), std::string::npos);
    EXPECT_NE(decode_error("hello, world, this is plain text!").find("magic"), std::string::npos);
}

TEST(ModelIo, OutOfRangeValuesAreRejectedWithTheirName) {
    const Model good = example_model();
    auto with = [&](auto mutate) {
        Model m = good;
        mutate(m);
        return decode_error(encode_model(m));  // encode does not validate; decode must
    };
    EXPECT_NE(with([](Model& m) { m.channels[0].strata[1].delta = -3; }).find("delta"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.table_size = 33; }).find("table_size"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].frequency[7] = 0.9f; }).find("frequency"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].amplitude.pop_back(); }).find("amplitude"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].strata[1].first += 1; }).find("contiguous"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].variance = 0; }).find("variance"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.input_width = 3; }).find("input size"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels.clear(); }).find("channels"), std::string::npos);
    ASSERT_TRUE(good.channels[0].structure.present());
    EXPECT_NE(with([](Model& m) { m.channels[0].structure.terms[3] = 1.0f; }).find("phase"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].structure.terms.pop_back(); }).find("term table"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].structure.blocks_x = 0; }).find("block grid"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].structure.proportion = 2; }).find("proportion"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) {
                  m.channels[0].strata.clear();
                  m.channels[0].amplitude.clear();
                  m.channels[0].frequency.clear();
                  m.channels[0].structure = Structure{};
              }).find("neither strata nor structure"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.turbulence.amplitude[0] = -1; }).find("turbulence"),
              std::string::npos);
    // Finite is not enough: squares of a pixel's terms must not overflow (found by fuzz_model).
    EXPECT_NE(with([](Model& m) { m.channels[0].amplitude[0] = 4e30f; }).find("amplitude is outside 0..1e9"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].structure.terms[2] = 4e30f; }).find("amplitude is outside 0..1e9"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].mean = 2e9f; }).find("mean"), std::string::npos);
}

// Names become EXR channel names and message text: a NUL, a newline, a space, an empty or a
// repeated name would abort OpenEXR or break a one-line message (issue #12's reproducers).
TEST(ModelIo, ChannelNamesAreExrNames) {
    Model good = example_model();
    good.channels.push_back(good.channels[0]);
    good.channels[1].name = "Z";
    std::string err;
    ASSERT_TRUE(validate_model(good, err)) << err;
    for (const std::string& bad : {std::string(1, '\0'), std::string("a\nb"), std::string("two words"), std::string(),
                                  std::string(33, 'x'), std::string("\x7f"), std::string("caf\xc3\xa9")}) {
        Model m = good;
        m.channels[0].name = bad;
        EXPECT_NE(decode_error(encode_model(m)).find("channel 0: name is not"), std::string::npos) << bad;
    }
    Model dup = good;
    dup.channels[1].name = dup.channels[0].name;
    EXPECT_NE(decode_error(encode_model(dup)).find("is also channel 0's"), std::string::npos);
}

// The structure's scalars are checked even in a channel without structure (r = 0).
TEST(ModelIo, StructureFieldsAreCheckedWithoutAStructure) {
    Image im = test::filtered_noise(64, 5, 0.4, 0.1, test::oriented_bandpass);
    AnalysisOptions opt;
    opt.structure = 0;
    Model good;
    std::string err;
    ASSERT_TRUE(analyze(im, opt, good, err)) << err;
    ASSERT_FALSE(good.channels[0].structure.present());
    auto with = [&](auto mutate) {
        Model m = good;
        mutate(m.channels[0].structure);
        return decode_error(encode_model(m));
    };
    EXPECT_NE(with([](Structure& s) { s.halvings = 1048576; }).find("halvings"), std::string::npos);
    EXPECT_NE(with([](Structure& s) { s.region_fraction = 4095; }).find("region fraction"), std::string::npos);
    EXPECT_NE(with([](Structure& s) { s.relative_error = -0.5f; }).find("relative error"), std::string::npos);
    EXPECT_NE(with([](Structure& s) { s.energy = -1; }).find("energy"), std::string::npos);
}

// The cost of a pixel is bounded by the model limits (docs/model-format.md): what analyze can
// produce passes, anything costlier is refused.
TEST(ModelIo, CostLimitsAreWhatAnalyzeProduces) {
    Image im = test::filtered_noise(64, 5, 0.4, 0.1, test::oriented_bandpass);
    AnalysisOptions opt;
    opt.cosines = kMaxCosines;
    opt.strata = kMaxStrata;
    Model big;
    std::string err;
    ASSERT_TRUE(analyze(im, opt, big, err)) << err;
    ASSERT_TRUE(validate_model(big, err)) << err;  // the largest analysis validates
    const Model good = example_model();
    auto with = [&](auto mutate) {
        Model m = good;
        mutate(m);
        return decode_error(encode_model(m));
    };
    EXPECT_NE(with([](Model& m) { m.cosines = kMaxModelCosines + 1; }).find("cosines"), std::string::npos);
    // More cosines in a channel than the model's J: the stratum table grows by one cosine.
    EXPECT_NE(with([](Model& m) {
                  Channel& ch = m.channels[0];
                  m.cosines = uint32_t(ch.amplitude.size() + ch.structure.cosines) - 1;
              }).find("more than the model's J"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) {
                  Channel& t = m.turbulence;
                  const uint32_t extra = kMaxTurbulenceCosines;  // one stratum of 64 more cosines
                  Stratum st = t.strata.back();
                  st.first = uint32_t(t.amplitude.size()), st.count = extra;
                  t.strata.push_back(st);
                  t.amplitude.resize(t.amplitude.size() + extra, 0.1f);
                  t.frequency.resize(t.frequency.size() + size_t(extra) * m.table_size * 2, 0.1f);
              }).find("turbulence"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) {
                  Structure& s = m.channels[0].structure;
                  s.blocks_x = 512, s.blocks_y = 64;  // 2^15 blocks of J_R >= 9 cosines: > 2^18 terms
                  ASSERT_GE(s.cosines, 9u);
                  s.terms.assign(s.block_count() * s.cosines * 4, 0.0f);
              }).find("terms"),
              std::string::npos);
}

TEST(ModelIo, ColourModelRoundTripsAndItsPaletteIsValidated) {
    Model a;
    std::string err;
    ASSERT_TRUE(analyze(test::palette_texture(64, 3), AnalysisOptions{}, a, err)) << err;
    ASSERT_TRUE(a.palette.present());
    const std::string bytes = encode_model(a);
    Model b;
    ASSERT_TRUE(decode_model(bytes, b, err)) << err;
    EXPECT_EQ(encode_model(b), bytes);
    float ca[3], cb[3];
    for (int i = 0; i < 50; ++i) {
        evaluate(a, prepare_eval(a, EvalParams{4}), i * 3.3, i * 1.7, ca);
        evaluate(b, prepare_eval(b, EvalParams{4}), i * 3.3, i * 1.7, cb);
        for (int c = 0; c < 3; ++c) EXPECT_EQ(ca[c], cb[c]);
    }
    auto with = [&](auto mutate) {
        Model m = a;
        mutate(m);
        return decode_error(encode_model(m));
    };
    EXPECT_NE(with([](Model& m) { m.palette.threshold[0] = m.palette.index_value[0] - 1; })
                  .find("threshold 0"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.palette.colour.pop_back(); }).find("palette"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.palette.v_min[1] = m.palette.v_max[1] + 1; }).find("v_min"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels.pop_back(); }).find("2 channels"), std::string::npos);
}

// Value tables (eq. M22): round-trip in the payload, optional (a --histogram off model has none
// and keeps its bytes), and validated: knots, domain, order, finiteness, one per palette colour.
TEST(ModelIo, ValueTablesRoundTripAndAreValidated) {
    Model a = example_model();
    ASSERT_TRUE(a.channels[0].histogram.present());
    Model b;
    std::string err;
    ASSERT_TRUE(decode_model(encode_model(a), b, err)) << err;
    EXPECT_EQ(b.channels[0].histogram.y, a.channels[0].histogram.y);
    EXPECT_EQ(b.channels[0].histogram.z_lo, a.channels[0].histogram.z_lo);
    Model plain = a;
    plain.channels[0].histogram = ValueTable{};
    EXPECT_EQ(encode_model(plain).find("histogram"), std::string::npos);
    ASSERT_TRUE(decode_model(encode_model(plain), b, err)) << err;
    EXPECT_FALSE(b.channels[0].histogram.present());
    auto with = [&](auto mutate) {
        Model m = a;
        mutate(m.channels[0].histogram);
        return decode_error(encode_model(m));
    };
    EXPECT_NE(with([](ValueTable& t) { t.y[10] = t.y[9] - 1; }).find("non-decreasing"), std::string::npos);
    EXPECT_NE(with([](ValueTable& t) { t.y.resize(1); }).find("knots"), std::string::npos);
    EXPECT_NE(with([](ValueTable& t) { t.y.resize(5000, t.y.back()); }).find("knots"), std::string::npos);
    EXPECT_NE(with([](ValueTable& t) { t.z_hi = t.z_lo; }).find("domain"), std::string::npos);
    EXPECT_NE(with([](ValueTable& t) { t.z_lo = -41; }).find("domain"), std::string::npos);
    EXPECT_NE(with([](ValueTable& t) { t.y.back() = std::numeric_limits<float>::infinity(); }).find("finite"),
              std::string::npos);
    EXPECT_NE(with([](ValueTable& t) { t.y.back() = 2e9f; }).find("finite"), std::string::npos);
    Model colour;
    ASSERT_TRUE(analyze(test::palette_texture(64, 3), AnalysisOptions{}, colour, err)) << err;
    ASSERT_EQ(colour.palette.coordinate.size(), colour.palette.size());
    Model m = colour;
    m.palette.coordinate.pop_back();
    EXPECT_NE(decode_error(encode_model(m)).find("coordinate"), std::string::npos);
    m = colour;
    m.channels[0].histogram = a.channels[0].histogram;
    EXPECT_NE(decode_error(encode_model(m)).find("colour model"), std::string::npos);
}

TEST(ModelIo, FileErrorsNameThePath) {
    Model m;
    std::string err;
    EXPECT_FALSE(read_model("/nonexistent/dir/x.lrp", m, err));
    EXPECT_NE(err.find("/nonexistent/dir/x.lrp"), std::string::npos);
    auto dir = std::filesystem::temp_directory_path();
    EXPECT_FALSE(read_model(dir.string(), m, err));
    EXPECT_NE(err.find("not a regular file"), std::string::npos);

    auto path = (dir / "lrp_model_io_test.lrp").string();
    ASSERT_TRUE(write_model(path, example_model(), err)) << err;
    ASSERT_TRUE(read_model(path, m, err)) << err;
    std::filesystem::resize_file(path, 100);
    EXPECT_FALSE(read_model(path, m, err));
    EXPECT_EQ(err.rfind(path + ": truncated", 0), 0u) << err;
    std::remove(path.c_str());
    // A model that does not validate is not written, and nothing is left behind.
    Model bad = example_model();
    bad.cosines = 0;
    EXPECT_FALSE(write_model(path, bad, err));
    EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace lrp
