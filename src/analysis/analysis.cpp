// SPDX-License-Identifier: BSD-3-Clause
// analyze(): the by-example pipeline of the supplement's section 3, channel by channel.
#include <lrp/analysis.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "analysis/histogram_fit.h"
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
// The smallest structure block a budgeted analysis makes (r < 1), px.
constexpr double kMinBudgetBlockSide = 16.0;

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
    if (!check_analysis_options(opt, error)) return false;
    for (size_t i = 0; i < image.pixels.size(); ++i)
        if (!std::isfinite(image.pixels[i]))
            return fail(error, "pixel (" + std::to_string((i / image.channels) % image.width) + ", " +
                                   std::to_string((i / image.channels) / image.width) + ") is NaN or infinite");
    return true;
}

double mean_square(const std::vector<float>& v) {
    double s = 0;
    for (float x : v) s += double(x) * x;
    return v.empty() ? 0.0 : s / double(v.size());
}

// J_R of a channel of `cosines` (supplement section 3): r J, at least 1 and at most J - 1 for
// 0 < r < 1, J at r = 1; 0 for r = 0 or a J of 1 at 0 < r < 1 (which analyze() refuses).
uint32_t structure_cosines(double r, uint32_t cosines) {
    if (r >= 1.0) return cosines;
    if (!(r > 0.0) || cosines < 2) return 0;
    return uint32_t(std::clamp<long>(std::lround(r * cosines), 1L, long(cosines) - 1));
}

// What a channel's structure may cost and what it reached (docs/method.md, section 11,
// "Compact models"): at most `max_floats` floats of terms, blocks no smaller than `min_side`.
struct StructureBudget {
    size_t max_floats = size_t(1) << 20;
    double min_side = 4.0;
    // Out: the structure stopped before its error goal, at this relative error and goal.
    bool limited = false;
    double reached = 0, goal = 0;
};

// One scalar channel (docs/method.md, sections 3-11): mean, structure with r J cosines per
// block, random phase with the rest. A constant channel (possible for a palette's index or
// coordinate) keeps only its mean.
bool analyze_channel(const std::vector<float>& values, int w, int h, const std::string& name,
                     uint32_t cosines, const AnalysisOptions& opt, int n, StructureBudget& budget,
                     const ValueTable* histogram, const std::vector<float>* original, Channel& ch,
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
    if (r > 0.0 && r < 1.0 && cosines < 2) return error = "0 < r < 1 needs at least 2 cosines per channel", false;
    const uint32_t j_structure = structure_cosines(r, cosines);
    // What the random phase models: the channel less its structure.
    const std::vector<float>* residual = &y0;
    StructureSplit split;
    double shown_var = 0;
    if (j_structure > 0) {
        split = split_structure(y0, w, h, r);
        ch.structure.proportion = float(r);
        ch.structure.energy = float(split.energy);
        ch.structure.region_fraction = float(split.region_fraction);
        BlockOptions blocks;
        blocks.reference_rms = std::sqrt(var);
        const auto range = std::minmax_element(values.begin(), values.end());
        blocks.peak = double(*range.second) - double(*range.first);
        blocks.max_terms = budget.max_floats;
        blocks.min_side = budget.min_side;
        fit_structure_blocks(split.structure, w, h, j_structure, blocks, ch.structure);
        // Relative to the structure's RMS, as `info` reports the error.
        const double rms = std::sqrt(split.energy);
        budget.goal = rms > 0 ? blocks.goal() / rms : 0.0;
        budget.reached = ch.structure.relative_error;
        budget.limited = budget.reached > budget.goal;
        // The random phase models everything the blocks do not show: the residual of R and
        // what the blocks missed of R (a budgeted structure's error), so no energy is lost.
        const std::vector<float> shown = structure_reconstruction(ch.structure, w, h);
        for (size_t i = 0; i < y0.size(); ++i) split.residual[i] = y0[i] - shown[i];
        residual = &split.residual;
        shown_var = mean_square(shown);
    }
    const uint32_t j_noise = cosines - j_structure;
    // The structure and the noise are independent in the output, so their variances add: the
    // noise carries what the blocks do not show, the example's variance less the blocks' (the
    // blocks' fit is not orthogonal to the rest of the example: measured on grass.png with 8 x 8
    // blocks, var(blocks) + var(residual) fell 5% short of the variance).
    const double residual_var = j_structure > 0 ? std::max(var - shown_var, 0.0) : mean_square(*residual);
    if (j_noise > 0 && residual_var > 1e-9 * var) {
        RandomPhaseOptions rp;
        rp.strata = opt.strata, rp.cosines = j_noise, rp.table_size = opt.table_size;
        rp.delta_scale = opt.delta_scale;
        std::vector<double> psd = example_psd(*residual, w, h, n, residual_var);
        if (histogram && original) {
            // Eq. M24: the PSD the Gaussian field needs for table(G) to have the example's.
            double om, ov;
            mean_variance(*original, om, ov);
            std::vector<float> o0(original->size());
            for (size_t i = 0; i < o0.size(); ++i) o0[i] = float((*original)[i] - om);
            const std::vector<double> factor =
                spectrum_correction(*histogram, example_psd(o0, w, h, n, ov), example_psd(y0, w, h, n, var), n);
            double before = 0, after = 0;
            for (size_t i = 0; i < psd.size(); ++i) before += psd[i], psd[i] *= factor[i], after += psd[i];
            if (after > 0)
                for (double& p : psd) p *= before / after;
        }
        fit_random_phase(sorted_bins(psd, n), n, rp, ch);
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

bool check_analysis_options(const AnalysisOptions& opt, std::string& error) {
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
    if (!(opt.max_kb > 0.0 && opt.max_kb <= kMaxBudgetKb))
        return fail(error, "size budget (max KB) must be in (0, 1e6]");
    if (opt.colors < 1 || opt.colors > kMaxColors)
        return fail(error, "colours (K) must be in 1.." + std::to_string(kMaxColors));
    return true;
}

bool analyze(const Image& image, const AnalysisOptions& opt, Model& model, std::string& error,
             std::string* note_out, std::string* budget_out) {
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
        if (opt.histogram) gaussianise_coordinate(split, image);
        m.palette = std::move(split.palette);
        note = split.note;
        // Supplement section 2: J cosines for the index, J/2 for the coordinate.
        signals.push_back({"I", std::move(split.index), opt.cosines});
        signals.push_back({"v", std::move(split.variation), std::max(1U, opt.cosines / 2)});
    } else {
        signals.push_back({"Y", std::move(y), opt.cosines});
    }
    // The size budget (--max-kb; docs/method.md, "Compact models"): what the model holds besides
    // the structure is known before any fit (the random phase's tables, the value tables, the
    // turbulence, the header); the structure channels share the rest in proportion to their J_R.
    // At r = 1 the structure reproduces the example, and the budget does not apply.
    const double r = opt.structure;
    const bool budgeted = r < 1.0;
    std::vector<StructureBudget> budgets(signals.size());
    if (budgeted && r > 0.0) {
        const double per_cosine = 1.0 + 2.0 * opt.table_size;  // an amplitude and M frequencies
        double fixed = 4096.0 + 24.0;  // the JSON header, measured at most ~3 KB, and the prologue
        uint64_t structure_cosine_sum = 0;
        for (const Signal& sig : signals) {
            const uint32_t jr = structure_cosines(r, sig.cosines);
            fixed += 4.0 * (per_cosine * (sig.cosines - jr) + (opt.histogram ? kValueTableKnots : 0));
            structure_cosine_sum += jr;
        }
        fixed += 4.0 * per_cosine * kTurbulenceCosines;
        if (image.channels >= 3 && opt.histogram) fixed += 4.0 * kValueTableKnots * opt.colors + 4096.0;
        const double left = std::max(0.0, opt.max_kb * 1024.0 - fixed);
        for (size_t s = 0; s < signals.size(); ++s) {
            const uint32_t jr = structure_cosines(r, signals[s].cosines);
            budgets[s].max_floats = std::min<size_t>(budgets[s].max_floats,
                                                     size_t(left / 4.0 * double(jr) / double(structure_cosine_sum)));
            // Blocks model the structure, they do not store the example: no smaller than 16 px.
            budgets[s].min_side = kMinBudgetBlockSide;
        }
    }
    std::string gave_up;
    for (size_t s = 0; s < signals.size(); ++s) {
        Signal& sig = signals[s];
        Channel ch;
        // Eq. M22: a grey channel is analysed Gaussianised and keeps the table back.
        ValueTable histogram;
        std::vector<float> original;
        if (opt.histogram && !m.palette.present()) {
            Gaussianised g = gaussianise(sig.values);
            original = std::move(sig.values);
            sig.values = std::move(g.values);
            histogram = std::move(g.table);
        }
        if (!analyze_channel(sig.values, w, h, sig.name, sig.cosines, opt, n, budgets[s],
                             histogram.present() ? &histogram : nullptr, original.empty() ? nullptr : &original, ch,
                             error))
            return false;
        ch.histogram = std::move(histogram);
        if (budgeted && budgets[s].limited) {
            char text[200];
            std::snprintf(text, sizeof text, "%sstructure of %s stopped at %ux%u blocks, error %.3f (goal %.3f)",
                          gave_up.empty() ? "" : "; ", sig.name.c_str(), ch.structure.blocks_x,
                          ch.structure.blocks_y, budgets[s].reached, budgets[s].goal);
            gave_up += text;
        }
        m.channels.push_back(std::move(ch));
    }
    // Turbulence only moves n_R, so a model without structure does not carry it.
    const bool any_structure =
        std::any_of(m.channels.begin(), m.channels.end(), [](const Channel& c) { return c.structure.present(); });
    if (any_structure && var > 0) m.turbulence = fit_turbulence(y0, w, h, n, var, opt);
    if (!validate_model(m, error)) return fail(error, "analysis made an invalid model: " + error);
    model = std::move(m);
    if (note_out) *note_out = note;
    if (budget_out) {
        const double kb = double(encode_model(model).size()) / 1024.0;
        char text[160];
        if (kb > opt.max_kb)
            std::snprintf(text, sizeof text, "%.1f KB, over the %.6g KB budget%s", kb, opt.max_kb,
                          budgeted ? "" : " (r = 1 reproduces the example: no budget)");
        else
            std::snprintf(text, sizeof text, "%.1f KB of the %.6g KB budget", kb, opt.max_kb);
        *budget_out = text;
        if (!gave_up.empty()) *budget_out += ": " + gave_up;
    }
    return true;
}

}  // namespace lrp
