// SPDX-License-Identifier: BSD-3-Clause
#include "tests/support/fidelity.h"

#include <chrono>
#include <stdexcept>

#include <lrp/model.h>
#include <lrp/engine.h>
#include <lrp/evaluate.h>
#include "src/analysis/spectral_distance.h"
#include "tests/support/synthetic.h"

namespace lrp::test {

std::vector<float> render_channel0(const Model& model, const EvalParams& params, int w, int h) {
    const size_t nc = model.output_channels();
    std::vector<float> all(size_t(w) * h * nc), out(size_t(w) * h);
    View view;
    view.plan = prepare_eval(model, params);
    render_fast(model, view, 0, 0, w, h, all.data());
    for (size_t i = 0; i < out.size(); ++i) out[i] = all[i * nc];
    return out;
}

std::vector<float> channel0(const Image& image) {
    std::vector<float> out(size_t(image.width) * image.height);
    for (size_t i = 0; i < out.size(); ++i) out[i] = image.pixels[i * image.channels];
    return out;
}

Fidelity measure_fidelity(const Image& input, const Image* truth, const AnalysisOptions& options, int render_size) {
    Model model;
    std::string error;
    if (!analyze(input, options, model, error)) throw std::runtime_error(error);
    Fidelity f;
    f.model_kb = double(encode_model(model).size()) / 1024.0;

    auto t0 = std::chrono::steady_clock::now();
    std::vector<float> out = render_channel0(model, EvalParams{1}, render_size, render_size);
    f.render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const Image& ref = truth ? *truth : input;
    const WelchOptions wo = metric_welch_options(input.width, input.height);
    std::vector<double> p_ref = welch_psd(ref.pixels.data(), ref.width, ref.height, wo);
    std::vector<double> p_out = welch_psd(out.data(), render_size, render_size, wo);
    f.lsd_db = log_spectral_distance_db(p_ref, p_out);

    Image ideal = spot_noise(input, render_size, 7);
    std::vector<double> p_ideal = welch_psd(ideal.pixels.data(), render_size, render_size, wo);
    f.ideal_lsd_db = log_spectral_distance_db(p_ref, p_ideal);

    f.variance_ratio =
        image_variance(out.data(), out.size()) / image_variance(input.pixels.data(), input.pixels.size());
    return f;
}

}  // namespace lrp::test
