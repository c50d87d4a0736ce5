// SPDX-License-Identifier: BSD-3-Clause
#include <lrp/model.h>

#include <gtest/gtest.h>

#include <limits>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <lrp/analysis.h>
#include <lrp/evaluate.h>
#include "tests/support/synthetic.h"

namespace lrp {
namespace {

Model example_model() {
    Image im = test::filtered_noise(128, 5, 0.4, 0.1, test::oriented_bandpass);
    Model m;
    std::string err;
    AnalysisOptions opt;
    opt.source = "bandpass";
    opt.structure = 0.3;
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

// The raster (8-bit codes of its levels, each row's differences deflated) comes back exactly,
// and a J = 50 model of a 128^2 example with its structure is tens of KB, not the 64 KB of its
// samples as floats.
TEST(ModelIo, J50ModelIsTensOfKilobytes) {
    const Model m = example_model();
    const Structure& st = m.channels[0].structure;
    ASSERT_TRUE(st.present());
    EXPECT_EQ(st.samples_x, 128u);
    EXPECT_LE(st.levels.size(), 256u);
    size_t bytes = encode_model(m).size();
    EXPECT_LT(bytes, 64u * 1024u);
    EXPECT_GT(bytes, 1024u);
    Model b;
    std::string err;
    ASSERT_TRUE(decode_model(encode_model(m), b, err)) << err;
    EXPECT_EQ(b.channels[0].structure.samples, st.samples);
    EXPECT_EQ(b.channels[0].structure.levels, st.levels);
}

TEST(ModelIo, EveryTruncationIsRejected) {
    std::string bytes = encode_model(example_model());
    EXPECT_EQ(decode_error(""), "empty file");
    for (size_t len = 1; len < bytes.size(); len += (len < 64 ? 1 : 97)) {
        std::string err = decode_error(bytes.substr(0, len));
        EXPECT_TRUE(err.find("truncated") != std::string::npos || err.find("magic") != std::string::npos)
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
    std::string v3 = bytes;
    v3[8] = 3;
    EXPECT_NE(decode_error(v3).find("version 3"), std::string::npos);
    // Version 1 held the structure as cosine blocks: named, with what to do.
    std::string v1 = bytes;
    v1[8] = 1;
    EXPECT_NE(decode_error(v1).find("analyse the example again"), std::string::npos);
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
    EXPECT_NE(with([](Model& m) { m.channels[0].strata[1].delta = -3; }).find("delta"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.table_size = 33; }).find("table_size"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].frequency[7] = 0.9f; }).find("frequency"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].amplitude.pop_back(); }).find("amplitude"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].strata[1].first += 1; }).find("contiguous"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].variance = 0; }).find("variance"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.input_width = 3; }).find("input size"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels.clear(); }).find("channels"), std::string::npos);
    ASSERT_TRUE(good.channels[0].structure.present());
    ASSERT_GE(good.channels[0].structure.levels.size(), 3u);
    // The raster: its levels increasing, every sample one of them (the file stores indices), its
    // size in range; a lie about it in the header is caught when its codes inflate.
    EXPECT_NE(with([](Model& m) {
                  Structure& st = m.channels[0].structure;
                  std::swap(st.levels[0], st.levels[1]);
              }).find("levels are not increasing"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].structure.levels.pop_back(); }).find("levels"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].structure.samples_x = 4; }).find("raster"), std::string::npos);
    {
        Model m = good;
        m.channels[0].structure.samples.pop_back();
        std::string err;
        EXPECT_FALSE(validate_model(m, err));
        EXPECT_NE(err.find("samples, its raster"), std::string::npos) << err;
    }
    EXPECT_NE(with([](Model& m) { m.channels[0].structure.levels.assign(300, 0.0f); }).find("levels"),
              std::string::npos);
    // The shift grid: present with a structure, its cell and lattice in range.
    EXPECT_NE(with([](Model& m) { m.shift.cell_x = 0; }).find("shift"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.shift.cell_y = 1e7f; }).find("shift: cell"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.shift.fade_x = 0; }).find("fade"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.shift.correlation_y = 1.5f; }).find("correlation"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.shift.correlation_x = -0.1f; }).find("correlation"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.shift.origin_y = -1; }).find("origin"), std::string::npos);
    EXPECT_NE(with([](Model& m) {
                  m.shift.lattice_rank = 2;
                  m.shift.lattice[0] = 10, m.shift.lattice[1] = 0, m.shift.lattice[2] = 20, m.shift.lattice[3] = 0.1f;
              }).find("parallel"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) {
                  m.shift.lattice_rank = 1;
                  m.shift.lattice[0] = 0.1f, m.shift.lattice[1] = 0;
              }).find("lattice vector"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.channels[0].structure.proportion = 2; }).find("proportion"), std::string::npos);
    EXPECT_NE(with([](Model& m) {
                  m.channels[0].strata.clear();
                  m.channels[0].amplitude.clear();
                  m.channels[0].frequency.clear();
                  m.channels[0].structure = Structure{};
              }).find("neither strata nor structure"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.turbulence.amplitude[0] = -1; }).find("turbulence"), std::string::npos);
    // Finite is not enough: squares of a pixel's terms must not overflow (found by fuzz_model).
    EXPECT_NE(with([](Model& m) { m.channels[0].amplitude[0] = 4e30f; }).find("amplitude is outside 0..1e9"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) {
                  Structure& st = m.channels[0].structure;
                  for (float& v : st.samples)
                      if (v == st.levels.back()) v = 4e30f;
                  st.levels.back() = 4e30f;
              }).find("within 1e9"),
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
    {
        Model m = good;
        m.channels[0].structure.samples_x = 64;  // the file cannot say this; a host's model can
        std::string err;
        EXPECT_FALSE(validate_model(m, err));
        EXPECT_NE(err.find("no samples"), std::string::npos) << err;
    }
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
    opt.structure = 0.5;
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
    // More cosines in a channel than the model's J.
    EXPECT_NE(with([](Model& m) {
                  Channel& ch = m.channels[0];
                  m.cosines = uint32_t(ch.amplitude.size()) - 1;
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
                  s.samples_x = 2048, s.samples_y = 4096;  // 2^23 samples: above 2^22
                  s.samples.assign(size_t(2048) * 4096, s.levels.front());
              }).find("raster"),
              std::string::npos);
}

TEST(ModelIo, ColourModelRoundTripsAndItsPaletteIsValidated) {
    Model a;
    std::string err;
    AnalysisOptions structured;
    structured.structure = 0.3;
    ASSERT_TRUE(analyze(test::palette_texture(64, 3), structured, a, err)) << err;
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
    EXPECT_NE(with([](Model& m) { m.palette.threshold[0] = m.palette.index_value[0] - 1; }).find("threshold 0"),
              std::string::npos);
    EXPECT_NE(with([](Model& m) { m.palette.colour.pop_back(); }).find("palette"), std::string::npos);
    EXPECT_NE(with([](Model& m) { m.palette.v_min[1] = m.palette.v_max[1] + 1; }).find("v_min"), std::string::npos);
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
    AnalysisOptions structured;
    structured.structure = 0.3;
    ASSERT_TRUE(analyze(test::palette_texture(64, 3), structured, colour, err)) << err;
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
