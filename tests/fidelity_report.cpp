// SPDX-License-Identifier: BSD-3-Clause
// lrp_fidelity_report: LSD, ideal LSD and variance ratio for example images and cosine budgets.
//   lrp_fidelity_report [--size N] [--cosines 30,50,60] [--structure R] [--delta-scale S] IMAGE...
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/fidelity.h"
#include "tests/support/examples.h"

int main(int argc, char** argv) {
    int size = 2048;
    std::vector<unsigned> budgets = {30, 50, 60};
    float delta_scale = 1.0f;
    double structure = 0.0;
    std::vector<std::string> images;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--size" && i + 1 < argc) {
            size = std::atoi(argv[++i]);
        } else if (a == "--delta-scale" && i + 1 < argc) {
            delta_scale = float(std::atof(argv[++i]));
        } else if (a == "--structure" && i + 1 < argc) {
            structure = std::atof(argv[++i]);
        } else if (a == "--cosines" && i + 1 < argc) {
            budgets.clear();
            std::stringstream ss(argv[++i]);
            for (std::string t; std::getline(ss, t, ',');) budgets.push_back(unsigned(std::stoul(t)));
        } else {
            images.push_back(a);
        }
    }
    std::printf("%-12s %4s %9s %9s %9s %8s %8s\n", "image", "J", "LSD(dB)", "ideal", "excess", "var", "KB");
    for (const std::string& path : images) {
        lrp::Image im;
        if (!lrp::test::load_example(path, im)) return 1;
        if (size < im.width || size < im.height) {
            std::fprintf(stderr, "%s: --size %d is smaller than the image\n", path.c_str(), size);
            return 1;
        }
        for (unsigned j : budgets) {
            lrp::AnalysisOptions opt;
            opt.cosines = j;
            opt.delta_scale = delta_scale;
            opt.structure = structure;
            lrp::test::Fidelity f = lrp::test::measure_fidelity(im, nullptr, opt, size);
            std::string name = path.substr(path.find_last_of('/') + 1);
            std::printf("%-12s %4u %9.3f %9.3f %9.3f %8.4f %8.1f\n", name.c_str(), j, f.lsd_db, f.ideal_lsd_db,
                        f.lsd_db - f.ideal_lsd_db, f.variance_ratio, f.model_kb);
            std::fflush(stdout);
        }
    }
    return 0;
}
