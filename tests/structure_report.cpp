// SPDX-License-Identifier: BSD-3-Clause
// lrp_structure_report: the r sweep of the supplement's fig. 8 / fig. 12 for example images:
// |R|, raster, PSNR of n_R against the input, model size, analysis time.
//   lrp_structure_report [--cosines J] [--crop N] IMAGE...
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "tests/support/fidelity.h"
#include "tests/support/examples.h"
#include "tests/support/metrics.h"
#include <lrp/model.h>

int main(int argc, char** argv) {
    unsigned cosines = 50;
    int crop = 0;
    std::vector<std::string> images;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--cosines" && i + 1 < argc)
            cosines = unsigned(std::atoi(argv[++i]));
        else if (a == "--crop" && i + 1 < argc)
            crop = std::atoi(argv[++i]);
        else
            images.push_back(a);
    }
    std::printf("%-12s %5s %4s %9s %9s %6s %9s %9s %8s\n", "image", "size", "r", "|R|(%)", "raster", "levels",
                "PSNR(dB)", "model KB", "time s");
    for (const std::string& path : images) {
        lrp::Image im;
        if (!lrp::test::load_example(path, im)) return 1;
        if (crop > 0 && crop <= im.width && crop <= im.height) {
            lrp::Image c(crop, crop, im.channels);
            for (int y = 0; y < crop; ++y)
                for (int x = 0; x < crop; ++x)
                    for (int k = 0; k < im.channels; ++k) c.at(x, y, k) = im.at(x, y, k);
            im = c;
        }
        const std::vector<float> y = lrp::test::channel0(im);
        for (double r : {0.0, 0.1, 0.3, 0.5, 1.0}) {
            lrp::AnalysisOptions opt;
            opt.cosines = cosines;
            opt.structure = r;
            lrp::Model m;
            std::string err;
            auto t0 = std::chrono::steady_clock::now();
            if (!lrp::analyze(im, opt, m, err)) {
                std::fprintf(stderr, "%s\n", err.c_str());
                return 1;
            }
            double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            const lrp::Structure& st = m.channels[0].structure;
            std::vector<float> out =
                lrp::test::render_channel0(m, lrp::EvalParams{0, lrp::Layer::Structure}, im.width, im.height);
            double psnr = lrp::test::best_psnr_db(y, out, im.width, im.height, 2);
            std::string name = path.substr(path.find_last_of('/') + 1);
            std::printf("%-12s %5d %4.1f %9.3f %4ux%-4u %6zu %9.2f %9.1f %8.2f\n", name.c_str(), im.width, r,
                        100.0 * st.region_fraction, st.samples_x, st.samples_y, st.levels.size(), psnr,
                        double(lrp::encode_model(m).size()) / 1024.0, secs);
            std::fflush(stdout);
        }
    }
    return 0;
}
