// SPDX-License-Identifier: BSD-3-Clause
#include <lrp/model.h>

#include <gtest/gtest.h>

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
