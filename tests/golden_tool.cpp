// SPDX-License-Identifier: BSD-3-Clause
// lrp_golden write DIR: the golden vectors of the models in DIR (tests/ref/README.md), from the
// reference evaluator. lrp_golden check DIR: how many stored values the evaluator of this build
// reproduces bit for bit, and the largest differences. Rewrite them only when the texture is
// meant to change, and say so in the commit.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <lrp/lrp.h>

#include "tests/support/golden.h"

using namespace lrp;

namespace {

constexpr int kPoints = 1000;

bool read_text(const std::string& path, std::string& text) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    text = s.str();
    return bool(in) || !text.empty();
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3 || (std::string(argv[1]) != "write" && std::string(argv[1]) != "check")) {
        std::fprintf(stderr, "usage: lrp_golden write|check DIR\n");
        return 2;
    }
    const bool write = std::string(argv[1]) == "write";
    const std::string dir = argv[2];
    int failures = 0;
    for (const std::string& name : test::golden_models()) {
        Model m;
        std::string err;
        if (!read_model(dir + "/" + name + ".lrp", m, err)) {
            std::fprintf(stderr, "lrp_golden: %s\n", err.c_str());
            return 1;
        }
        test::GoldenFile file;
        file.model_id = model_identity(m);
        file.seed = m.seed;
        const std::string csv = dir + "/" + name + ".csv";
        if (write) {
            file.points = test::golden_points(m, kPoints);
            test::evaluate_golden(m, file.seed, file.points);
            std::ofstream(csv) << test::format_golden(file, name + ".lrp");
            std::printf("%s: %zu points\n", csv.c_str(), file.points.size());
            continue;
        }
        std::string text;
        test::GoldenFile stored;
        if (!read_text(csv, text) || !test::parse_golden(text, stored, err)) {
            std::fprintf(stderr, "lrp_golden: %s: %s\n", csv.c_str(), err.c_str());
            return 1;
        }
        std::vector<test::GoldenPoint> now = stored.points;
        test::evaluate_golden(m, stored.seed, now);
        size_t exact = 0, values = 0;
        double worst = 0;
        for (size_t i = 0; i < now.size(); ++i) {
            const auto& a = stored.points[i];
            const auto& b = now[i];
            for (size_t k = 0; k < a.out.size(); ++k, ++values) {
                exact += a.out[k] == b.out[k];
                worst = std::max(worst, double(std::fabs(a.out[k] - b.out[k])));
            }
        }
        std::printf("%s: %zu of %zu values bit-exact, max difference %.3g\n", name.c_str(), exact, values, worst);
        failures += exact != values;
    }
    return failures ? 1 : 0;
}
