// SPDX-License-Identifier: BSD-3-Clause
#include "fidelity.h"

#include <chrono>
#include <stdexcept>

#include "model_io.h"
#include "render.h"
#include "spectral_distance.h"
#include "synthetic.h"

namespace lrp::test {

Fidelity measure_fidelity(const Image& input, const Image* truth, const AnalysisOptions& options,
                          int render_size) {
    Model model;
    std::string error;
    if (!analyze(input, options, model, error)) throw std::runtime_error(error);
    Fidelity f;
    f.model_kb = double(encode_model(model).size()) / 1024.0;

    std::vector<float> out(size_t(render_size) * render_size);
    View view;
    view.seed = 1;
    auto t0 = std::chrono::steady_clock::now();
    render_reference(model, view, 0, 0, render_size, render_size, out.data());
    f.render_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const Image& ref = truth ? *truth : input;
    const WelchOptions wo = metric_welch_options(input.width, input.height);
    std::vector<double> p_ref = welch_psd(ref.pixels.data(), ref.width, ref.height, wo);
    std::vector<double> p_out = welch_psd(out.data(), render_size, render_size, wo);
    f.lsd_db = log_spectral_distance_db(p_ref, p_out);

    Image ideal = spot_noise(input, render_size, 7);
    std::vector<double> p_ideal = welch_psd(ideal.pixels.data(), render_size, render_size, wo);
    f.ideal_lsd_db = log_spectral_distance_db(p_ref, p_ideal);

    f.variance_ratio = image_variance(out.data(), out.size()) /
                       image_variance(input.pixels.data(), input.pixels.size());
    return f;
}

}  // namespace lrp::test
