// SPDX-License-Identifier: BSD-3-Clause
// analyze(): the by-example pipeline of the supplement's section 3, channel by channel.
#include <lrp/analysis.h>

#include <algorithm>
#include <cmath>

#include "analysis/palette_fit.h"
#include "analysis/random_phase_fit.h"
#include "analysis/structure_fit.h"
#include "core/constants.h"

namespace lrp {

namespace {

// The turbulence n_T (eq. M13): a random-phase noise of the strongest 1 / kTurbulenceParts of the
// spectrum (a third), with 3 strata of 4 cosines.
constexpr double kTurbulenceParts = 3.0;
constexpr uint32_t kTurbulenceStrata = 3, kTurbulenceCosines = 12;

bool fail(std::string& error, std::string msg) {
    error = std::move(msg);
    return false;
}

void mean_variance(const std::vector<float>& v, double& mean, double& var) {
    mean = 0, var = 0;
    for (float x : v) mean += x;
    mean /= double(v.size());
    for (float x : v) var += (x - mean) * (x - mean);
    var /= double(v.size());
}

// Luminance (Rec. 709) of linear RGB, or the only channel.
std::vector<float> luminance_of(const Image& im) {
    std::vector<float> y(size_t(im.width) * im.height);
    for (size_t i = 0; i < y.size(); ++i) {
        const float* p = &im.pixels[i * im.channels];
        y[i] = im.channels >= 3 ? luminance(p[0], p[1], p[2]) : p[0];
    }
    return y;
}

// The largest variance of the luminance and of each colour channel: a colour image may vary in
// colour at constant luminance.
double largest_variance(const Image& im, double luminance_variance) {
    double spread = luminance_variance;
    const size_t n = size_t(im.width) * im.height;
    for (int c = 0; c < std::min(im.channels, 3); ++c) {
        double cm = 0, cv = 0;
        for (size_t i = 0; i < n; ++i) cm += im.pixels[i * im.channels + c];
        cm /= double(n);
        for (size_t i = 0; i < n; ++i) {
            const double d = im.pixels[i * im.channels + c] - cm;
            cv += d * d;
        }
        spread = std::max(spread, cv / double(n));
    }
    return spread;
}

// The options and the image, checked; false with one sentence in `error`.
bool check_input(const Image& image, const AnalysisOptions& opt, std::string& error) {
    if (image.width < kMinInputSide || image.height < kMinInputSide)
        return fail(error, "image is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                               ", smaller than the minimum " + std::to_string(kMinInputSide) + "x" +
                               std::to_string(kMinInputSide));
    if (image.channels < 1 || image.pixels.size() != size_t(image.width) * image.height * size_t(image.channels))
        return fail(error, "image buffer does not match its size");
    if (opt.cosines < 1 || opt.cosines > kMaxCosines)
        return fail(error, "cosines (J) must be in 1.." + std::to_string(kMaxCosines));
    if (opt.strata < 1 || opt.strata > kMaxStrata)
        return fail(error, "strata (L) must be in 1.." + std::to_string(kMaxStrata));
    if (opt.table_size < 1 || opt.table_size > 1024 || (opt.table_size & (opt.table_size - 1)))
        return fail(error, "table size must be a power of two in 1..1024");
    if (!(opt.delta_scale >= 0.01f && opt.delta_scale <= 100.0f))
        return fail(error, "delta scale must be in 0.01..100");
    if (!(opt.structure >= 0.0 && opt.structure <= 1.0))
        return fail(error, "structure proportion r must be in [0, 1]");
    if (opt.colors < 1 || opt.colors > kMaxColors)
        return fail(error, "colours (K) must be in 1.." + std::to_string(kMaxColors));
    for (size_t i = 0; i < image.pixels.size(); ++i)
        if (!std::isfinite(image.pixels[i]))
            return fail(error, "pixel (" + std::to_string((i / image.channels) % image.width) + ", " +
                                   std::to_string((i / image.channels) / image.width) + ") is NaN or infinite");
    return true;
}

// One scalar channel (docs/method.md, sections 3-11): mean, structure with r J cosines per
// block, random phase with the rest. A constant channel (possible for a palette's index or
// coordinate) keeps only its mean.
bool analyze_channel(const std::vector<float>& values, int w, int h, const std::string& name,
                     uint32_t cosines, const AnalysisOptions& opt, int n, Channel& ch,
                     std::string& error) {
    ch.name = name;
    double mean, var;
    mean_variance(values, mean, var);
    ch.mean = float(mean);
    ch.variance = float(var);
    if (!(var > 1e-12 * std::max(1.0, mean * mean))) {
        ch.variance = 0;
        return true;
    }
    std::vector<float> y0(values.size());  // the mean-free channel
    for (size_t i = 0; i < values.size(); ++i) y0[i] = float(values[i] - mean);

    // Budget (supplement section 3): J_R = r J for the structure, the rest for random phase.
    const double r = opt.structure;
    uint32_t j_structure = 0;
    if (r >= 1.0) {
        j_structure = cosines;
    } else if (r > 0.0) {
        if (cosines < 2) return error = "0 < r < 1 needs at least 2 cosines per channel", false;
        j_structure = uint32_t(std::clamp<long>(std::lround(r * cosines), 1L, long(cosines) - 1));
    }
    // What the random phase models: the channel less its structure.
    const std::vector<float>* residual = &y0;
    StructureSplit split;
    if (j_structure > 0) {
        split = split_structure(y0, w, h, r);
        ch.structure.proportion = float(r);
        ch.structure.energy = float(split.energy);
        ch.structure.region_fraction = float(split.region_fraction);
        BlockOptions blocks;
        blocks.reference_rms = std::sqrt(var);
        const auto range = std::minmax_element(values.begin(), values.end());
        blocks.peak = double(*range.second) - double(*range.first);
        fit_structure_blocks(split.structure, w, h, j_structure, blocks, ch.structure);
        residual = &split.residual;
    }
    const uint32_t j_noise = cosines - j_structure;
    double residual_var = 0;
    for (float v : *residual) residual_var += double(v) * v;
    residual_var /= double(residual->size());
    if (j_noise > 0 && residual_var > 1e-9 * var) {
        RandomPhaseOptions rp;
        rp.strata = opt.strata, rp.cosines = j_noise, rp.table_size = opt.table_size;
        rp.delta_scale = opt.delta_scale;
        fit_random_phase(sorted_bins(example_psd(*residual, w, h, n, residual_var), n), n, rp, ch);
    }
    return true;
}

// True when every pixel has R = G = B: a grey image stored as colour stays grey.
bool is_grey(const Image& im) {
    for (size_t i = 0; i < size_t(im.width) * im.height; ++i) {
        const float* p = &im.pixels[i * im.channels];
        if (p[0] != p[1] || p[0] != p[2]) return false;
    }
    return true;
}

// n_T (eq. M13) from the mean-free luminance `y0` of variance `var`: the strongest bins holding
// 1 / kTurbulenceParts of the spectrum, scaled to unit variance so that sigma is in texture units.
Channel fit_turbulence(const std::vector<float>& y0, int w, int h, int n, double var, const AnalysisOptions& opt) {
    std::vector<SpectralBin> bins = sorted_bins(example_psd(y0, w, h, n, var), n);
    double share = 0, cumulative = 0;
    for (const SpectralBin& b : bins) share += b.energy / kTurbulenceParts;
    size_t keep = 0;
    while (keep < bins.size() && cumulative < share) cumulative += bins[keep++].energy;
    bins.resize(std::max<size_t>(keep, 1));
    for (SpectralBin& b : bins) b.energy /= cumulative, b.psd /= cumulative;
    Channel t;
    t.name = "turbulence";
    t.variance = 1.0f;
    RandomPhaseOptions rp;
    rp.strata = kTurbulenceStrata, rp.cosines = kTurbulenceCosines, rp.table_size = opt.table_size;
    rp.delta_scale = opt.delta_scale;
    fit_random_phase(bins, n, rp, t);
    return t;
}

}  // namespace

bool analyze(const Image& image, const AnalysisOptions& opt, Model& model, std::string& error,
             std::string* note_out) {
    if (!check_input(image, opt, error)) return false;
    const int w = image.width, h = image.height;
    std::vector<float> y = luminance_of(image);
    double mean, var;
    mean_variance(y, mean, var);
    if (!(largest_variance(image, var) > 1e-12 * std::max(1.0, mean * mean)))
        return fail(error, "image is constant (zero energy): nothing to synthesise");
    std::vector<float> y0(y.size());  // the mean-free luminance, for the turbulence
    for (size_t i = 0; i < y.size(); ++i) y0[i] = float(y[i] - mean);

    const int n = analysis_block_size(w, h);
    Model m;
    m.input_width = uint32_t(w);
    m.input_height = uint32_t(h);
    m.welch_block = uint32_t(n);
    m.table_size = opt.table_size;
    m.cosines = opt.cosines;
    m.strata_asked = opt.strata;
    m.delta_scale = opt.delta_scale;
    m.seed = opt.seed;
    m.source = opt.source;

    // The channels to synthesise: luminance, or the palette's index and coordinate (section 13).
    struct Signal {
        std::string name;
        std::vector<float> values;
        uint32_t cosines;
    };
    std::vector<Signal> signals;
    std::string note;
    if (image.channels >= 3 && !opt.grey && !is_grey(image)) {
        PaletteSplit split = split_palette(image, opt.colors);
        m.palette = std::move(split.palette);
        note = split.note;
        // Supplement section 2: J cosines for the index, J/2 for the coordinate.
        signals.push_back({"I", std::move(split.index), opt.cosines});
        signals.push_back({"v", std::move(split.variation), std::max(1U, opt.cosines / 2)});
    } else {
        signals.push_back({"Y", std::move(y), opt.cosines});
    }
    for (Signal& sig : signals) {
        Channel ch;
        if (!analyze_channel(sig.values, w, h, sig.name, sig.cosines, opt, n, ch, error)) return false;
        m.channels.push_back(std::move(ch));
    }
    // Turbulence only moves n_R, so a model without structure does not carry it.
    const bool any_structure =
        std::any_of(m.channels.begin(), m.channels.end(), [](const Channel& c) { return c.structure.present(); });
    if (any_structure && var > 0) m.turbulence = fit_turbulence(y0, w, h, n, var, opt);
    if (!validate_model(m, error)) return fail(error, "analysis made an invalid model: " + error);
    model = std::move(m);
    if (note_out) *note_out = note;
    return true;
}

}  // namespace lrp
