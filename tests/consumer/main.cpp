// SPDX-License-Identifier: BSD-3-Clause
// Analyses a synthetic example, renders it with both engines and prints one line; exits 1 if
// anything fails or the engines disagree. Only <lrp/lrp.h> is used, as a C++ user would.
#include <cmath>
#include <cstdio>
#include <vector>

#include <lrp/lrp.h>

int main() {
    lrp::Image image(64, 64, 1);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            image.at(x, y) = 0.5f + 0.2f * std::sin(0.3f * x + 0.1f * y) + 0.05f * std::cos(1.7f * x * y);
    lrp::Model model;
    std::string error;
    if (!lrp::analyze(image, lrp::AnalysisOptions{}, model, error)) {
        std::fprintf(stderr, "consumer: %s\n", error.c_str());
        return 1;
    }
    lrp::View view;
    view.plan = lrp::prepare_eval(model, lrp::EvalParams{3});
    std::vector<float> fast(32 * 32), ref(32 * 32);
    lrp::render_fast(model, view, 0, 0, 32, 32, fast.data());
    lrp::render_reference(model, view, 0, 0, 32, 32, ref.data());
    double worst = 0;
    for (size_t i = 0; i < fast.size(); ++i) worst = std::max(worst, double(std::fabs(fast[i] - ref[i])));
    std::printf("consumer: %zu strata, isa %s, max |fast - reference| %.3g\n", model.channels[0].strata.size(),
                lrp::isa_name(lrp::kernel_isa()), worst);
    return worst <= 1e-4 * std::sqrt(model.channels[0].variance) ? 0 : 1;
}
