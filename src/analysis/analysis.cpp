// SPDX-License-Identifier: BSD-3-Clause
// analyze(): the by-example pipeline of the supplement's section 3, channel by channel.
#include <lrp/analysis.h>
#include <lrp/engine.h>
#include <lrp/evaluate.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "src/analysis/histogram_fit.h"
#include "src/analysis/palette_fit.h"
#include "src/analysis/random_phase_fit.h"
#include "src/analysis/shift_fit.h"
#include "src/analysis/structure_fit.h"
#include "src/analysis/texture_statistics.h"
#include "src/core/constants.h"
#include "src/eval/prefilter.h"
#include "src/eval/structure_value.h"

namespace lrp {

namespace {

// The turbulence n_T (eq. M13): a random-phase noise of the strongest 1 / kTurbulenceParts of the
// spectrum (a third), with 3 strata of 4 cosines.
constexpr double kTurbulenceParts = 3.0;
constexpr uint32_t kTurbulenceStrata = 3, kTurbulenceCosines = 12;
// The share of a channel's variance below which its residual gets no random phase.
constexpr double kNegligibleResidual = 1e-3;
// What a grey channel's value table may cost of the spectrum at r = 0 beyond what a linear one
// costs, in dB of predicted log-spectral distance (choose_table_strength()).
constexpr double kTableSpectrumCost = 0.2;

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

// %g of v to `digits` significant digits.
std::string format_number(double v, int digits) {
    char text[32];
    std::snprintf(text, sizeof text, "%.*g", digits, v);
    return text;
}

double mean_square(const std::vector<float>& v) {
    double s = 0;
    for (float x : v) s += double(x) * x;
    return v.empty() ? 0.0 : s / double(v.size());
}

// An example's signals as the channels synthesise them (docs/method.md, sections 13, 18):
// luminance (Gaussianised, with its value table) or the palette's index and coordinate.
struct Signal {
    std::string name;
    std::vector<float> values;    // what the channel models
    std::vector<float> original;  // a Gaussianised grey channel's values before (eq. M24), else empty
    ValueTable histogram;         // its table back (eq. M22), or none
    uint32_t cosines = 0;
    double strength = 1.0;  // the table's at r = 0 (weakened_table(); 1 at r = 1)
    // A palette's index: what its values show, the luminance of the colours' means per pixel
    // (in `original`), and the step map from the index to it, for eq. M24 only (not stored).
    ValueTable shows;
    // Where eq. M24 corrects the spectrum: the PSDs of `original` and of `values` (each less its
    // mean), the same for every proportion and raster.
    std::vector<double> original_psd, values_psd;
    bool corrected() const { return (histogram.present() || shows.present()) && !original.empty(); }
};

// The PSD (example_psd()) of `v` less its mean.
std::vector<double> mean_free_psd(const std::vector<float>& v, int w, int h, int n) {
    double mean, var;
    mean_variance(v, mean, var);
    std::vector<float> v0(v.size());
    for (size_t i = 0; i < v0.size(); ++i) v0[i] = float(v[i] - mean);
    return example_psd(v0, w, h, n, var);
}

// The table a channel of proportion r keeps: weakened where the random phase carries the
// example (at r = 0, by `strength`), whole where the structure does (at r = 1, so that the
// structure layer gives the example back).
ValueTable signal_table(const Signal& sig, double r) {
    return sig.strength >= 1.0 ? sig.histogram : weakened_table(sig.histogram, sig.strength + (1.0 - sig.strength) * r);
}

// What the analysis needs of the example whatever r is.
struct Prepared {
    int w = 0, h = 0, n = 0;
    Model base;  // the model's fields that do not depend on r
    std::vector<Signal> signals;
    std::vector<float> y0;  // the mean-free luminance: the turbulence's, the lattice's
    double variance = 0;    // of the luminance
    Channel turbulence;     // n_T (eq. M13), where there may be a structure and a variance
    std::string note;
    // What choose_table_strength() gave up, if anything: the grey table's strength at r = 0 and
    // the predicted costs of the whole table and of that strength, dB.
    double table_strength = 1.0, whole_table_cost = 0, table_cost = 0;
};

// A channel's values less their mean, and whether they vary (a constant channel, possible for a
// palette's index or coordinate, keeps only its mean).
bool varies(double mean, double var) { return var > 1e-12 * std::max(1.0, mean * mean); }

bool mean_free(const std::vector<float>& values, std::vector<float>& y0, double& mean, double& var) {
    mean_variance(values, mean, var);
    if (!varies(mean, var)) return false;
    y0.resize(values.size());
    for (size_t i = 0; i < values.size(); ++i) y0[i] = float(values[i] - mean);
    return true;
}

// What the model of proportion r > 0 needs whatever its raster, computed once for the size
// budget's several rasters (build_budgeted()): each signal's structure image (eq. M9; empty for
// a constant signal) and the example's repeats (the shift grid's lattice and joints).
struct Split {
    std::vector<StructureSplit> structure;
    ShiftRepeats repeats;
};

Split split_signals(const Prepared& p, double r) {
    Split out;
    out.structure.resize(p.signals.size());
    if (r <= 0.0) return out;
    for (size_t c = 0; c < p.signals.size(); ++c) {
        std::vector<float> y0;
        double mean, var;
        if (mean_free(p.signals[c].values, y0, mean, var)) out.structure[c] = split_structure(y0, p.w, p.h, r);
    }
    out.repeats = find_repeats(p.y0, p.w, p.h);
    return out;
}

// The structure of proportion r of a channel (eq. M11) from its split, as a raster of
// samples_x x samples_y.
Structure channel_structure(const StructureSplit& split, int w, int h, double r, uint32_t samples_x,
                            uint32_t samples_y) {
    Structure st;
    st.proportion = float(r);
    st.region_fraction = float(split.region_fraction);
    make_structure_raster(split.structure, w, h, samples_x, samples_y, st);
    return st;
}

// One scalar channel (docs/method.md, sections 3-11) with the structure of proportion r as a
// raster of samples_x x samples_y, the random phase modelling the rest with the channel's J
// cosines. A constant channel (possible for a palette's index or coordinate) keeps only its mean.
bool analyze_channel(const Prepared& p, const Signal& sig, const StructureSplit& split, double r, uint32_t samples_x,
                     uint32_t samples_y, const ShiftFrame& shift, const AnalysisOptions& opt, Channel& ch,
                     std::string& error) {
    const int w = p.w, h = p.h, n = p.n;
    ch.name = sig.name;
    double mean, var;
    std::vector<float> y0;  // the mean-free channel
    const bool varies = mean_free(sig.values, y0, mean, var);
    ch.mean = float(mean);
    ch.variance = varies ? float(var) : 0.0f;
    if (!varies) return true;
    // What the random phase models: the channel less what the structure shows (the residual of
    // R, and what a raster coarser than the example misses of R), so no energy is lost.
    std::vector<float> residual = y0;
    double shown_var = 0;
    if (r > 0.0) {
        ch.structure = channel_structure(split, w, h, r, samples_x, samples_y);
        const std::vector<float> shown = structure_reconstruction(ch.structure, w, h);
        for (size_t i = 0; i < y0.size(); ++i) residual[i] = y0[i] - shown[i];
        shown_var = shifted_variance(ch.structure, shift, opt.seed, nullptr, 4, 65536);
    }
    // The structure and the noise are independent in the output, so their variances add: the
    // noise carries what the shifted structure does not show (measured: copies read inside the
    // example correlate at scales near the cell, and a power-complementary fade of correlated
    // copies adds variance), at most the residual's own (where the copies show less than the
    // structure, they show the statistics of the part of the example they read: docs/method.md,
    // section 12). A residual under kNegligibleResidual of the variance (a raster of the
    // example's size at r = 1 leaves only its quantisation, 60 dB down) is not worth J cosines a
    // pixel.
    const double own = mean_square(residual);
    const double residual_var = r > 0.0 ? std::clamp(var - shown_var, 0.0, own) : own;
    if (own > kNegligibleResidual * var && residual_var > kNegligibleResidual * var) {
        if (sig.cosines < 1) return error = "the random phase needs at least 1 cosine per channel", false;
        RandomPhaseOptions rp;
        rp.strata = opt.strata, rp.cosines = sig.cosines, rp.table_size = opt.table_size;
        rp.delta_scale = opt.delta_scale;
        std::vector<double> psd = example_psd(residual, w, h, n, residual_var);
        if (sig.corrected()) {
            const ValueTable table = sig.histogram.present() ? signal_table(sig, r) : sig.shows;
            // Eq. M24: the PSD the Gaussian field needs for table(G) to have the example's.
            const std::vector<double> factor = spectrum_correction(table, sig.original_psd, sig.values_psd, n);
            double before = 0, after = 0;
            for (size_t i = 0; i < psd.size(); ++i) before += psd[i], psd[i] *= factor[i], after += psd[i];
            if (after > 0)
                for (double& v : psd) v *= before / after;
        }
        fit_random_phase(sorted_bins(psd, n), n, rp, ch);
    }
    return true;
}

// How strong a grey channel's table is at r = 0 (docs/method.md, section 18, "What the table
// costs"): table(G) cannot have every spectrum (a bimodal table, mortar against brick, leaves a
// peaked one out of reach); the strongest of 1, 0.9, .. 0 whose predicted cost
// (table_spectrum_cost()) is within kTableSpectrumCost dB of a linear table's, or the option's;
// whole where the example has few values.
void choose_table_strength(Prepared& p, Signal& s, bool few_levels, const AnalysisOptions& opt) {
    if (opt.histogram_strength >= 0.0) {
        s.strength = std::min(1.0, opt.histogram_strength);
        return;
    }
    // An example of few values (a mask, a flat drawing) keeps them: values in between would be
    // new ones.
    if (few_levels) return;
    s.original_psd = mean_free_psd(s.original, p.w, p.h, p.n);
    const std::vector<double>& target = s.original_psd;
    double cost[11];
    for (int k = 0; k <= 10; ++k) cost[k] = table_spectrum_cost(weakened_table(s.histogram, 0.1 * k), target, p.n);
    int pick = 10;
    while (pick > 0 && cost[pick] > cost[0] + kTableSpectrumCost) --pick;
    s.strength = 0.1 * pick;
    p.table_strength = s.strength, p.whole_table_cost = cost[10], p.table_cost = cost[pick];
}

// The palette index shows the colours' luminances through thresholds: a step map of a Gaussian
// field, which moves energy between scales as a grey table does (eq. M24). So the index gets the
// grey channel's spectrum correction with that map, against the spectrum of the luminance of
// each pixel's colour mean (docs/method.md, section 13): the colours' layout keeps the example's
// spectrum where evenly or unevenly spaced index values alone would not.
void index_luminance(const Palette& pal, const std::vector<uint8_t>& colour, Signal& s) {
    const size_t k = pal.size();
    if (k < 2) return;
    std::vector<double> lum(k);
    for (size_t c = 0; c < k; ++c) lum[c] = luminance(pal.colour[3 * c], pal.colour[3 * c + 1], pal.colour[3 * c + 2]);
    s.original.resize(colour.size());
    for (size_t i = 0; i < colour.size(); ++i) s.original[i] = float(lum[colour[i]]);
    // The map on the index's own scale (its values have unit variance, M14): a colour from the
    // thresholds of M15, at 1024 knots on [-5, 5].
    ValueTable& t = s.shows;
    t.z_lo = -5.0f, t.z_hi = 5.0f;
    t.y.resize(1024);
    for (size_t j = 0; j < t.y.size(); ++j) {
        const float z = t.z_lo + (t.z_hi - t.z_lo) * float(j) / float(t.y.size() - 1);
        size_t c = 0;
        while (c + 1 < k && z > pal.threshold[c]) ++c;
        t.y[j] = float(lum[c]);
    }
    for (size_t j = 1; j < t.y.size(); ++j) t.y[j] = std::max(t.y[j], t.y[j - 1]);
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

// The model of proportion r: each channel with a raster of the example's size divided by
// `divisor` (rounded up, at least kMinStructureSide samples), the turbulence and the shift grid
// when there is a structure.
bool cancelled(const AnalysisOptions& opt, std::string& error) {
    if (!opt.cancel || !opt.cancel->load()) return false;
    error = "interrupted";
    return true;
}

bool build_model(const Prepared& p, const Split& split, double r, uint32_t divisor, const AnalysisOptions& opt,
                 Model& out, std::string& shift_why, std::string& error) {
    if (cancelled(opt, error)) return false;
    Model m = p.base;
    const uint32_t sx = std::max(kMinStructureSide, uint32_t((p.w + divisor - 1) / divisor));
    const uint32_t sy = std::max(kMinStructureSide, uint32_t((p.h + divisor - 1) / divisor));
    // The shift grid first (from the luminance; the channels' noise measures the shifted
    // structure against it).
    const double spacing = std::max(double(p.w) / sx, double(p.h) / sy);
    ShiftFit shift;
    if (r > 0.0) shift = fit_shift(split.repeats, p.w, p.h, spacing);
    ShiftFrame frame = shift_frame(shift.grid, uint32_t(p.w), uint32_t(p.h), spacing);
    if (frame.present() && !p.signals.empty()) {
        // The fades keep the variance of copies as correlated as those of the first channel (the
        // luminance, or the palette's index) measure (eq. M12b): copies lined up on a lattice
        // nearly agree, and a power-complementary fade would brighten every seam.
        if (!split.structure.front().structure.empty()) {
            double rx, ry;
            fade_correlation(channel_structure(split.structure.front(), p.w, p.h, r, sx, sy), frame, opt.seed, 4, rx,
                             ry);
            shift.grid.correlation_x = float(rx), shift.grid.correlation_y = float(ry);
            frame = shift_frame(shift.grid, uint32_t(p.w), uint32_t(p.h), spacing);
        }
    }
    for (size_t c = 0; c < p.signals.size(); ++c) {
        const Signal& sig = p.signals[c];
        Channel ch;
        if (!analyze_channel(p, sig, split.structure[c], r, sx, sy, frame, opt, ch, error)) return false;
        ch.histogram = sig.histogram.present() ? signal_table(sig, r) : ValueTable{};
        m.channels.push_back(std::move(ch));
    }
    // Turbulence only moves n_R, and shifting only shifts it: a model without structure carries
    // neither.
    const bool any_structure =
        std::any_of(m.channels.begin(), m.channels.end(), [](const Channel& c) { return c.structure.present(); });
    if (any_structure) {
        if (p.variance > 0) m.turbulence = p.turbulence;
        m.shift = shift.grid;
        shift_why = shift.why;
    }
    if (!validate_model(m, error)) return fail(error, "analysis made an invalid model: " + error);
    out = std::move(m);
    return true;
}

// build_model() within the size budget (--max-kb; docs/method.md, section 11, "Size"): the
// raster of the example's size, else coarser ones (every 2, 3, ... texels), the random phase
// modelling the detail they miss, until the model fits or the raster reaches its smallest.
// `gave_up` says what the budget cost.
bool build_budgeted(const Prepared& p, double r, const AnalysisOptions& opt, Model& out, std::string& shift_why,
                    std::string& gave_up, std::string& error) {
    const double limit = opt.max_kb * 1024.0;
    gave_up.clear();
    // The finest raster a model may hold (kMaxStructureSide a side, kMaxStructureSamples in all):
    // an example over 2048 px a side starts coarser (its raster of every pixel would not validate).
    uint32_t first = 1;
    const auto side = [&](int n, uint32_t d) { return uint64_t((uint32_t(n) + d - 1) / d); };
    while (side(p.w, first) > kMaxStructureSide || side(p.h, first) > kMaxStructureSide ||
           side(p.w, first) * side(p.h, first) > kMaxStructureSamples)
        ++first;
    if (cancelled(opt, error)) return false;
    const Split split = split_signals(p, r);
    // A build at one divisor: whether it fits the budget (or cannot be made smaller).
    double size = 0;
    const auto fits = [&](uint32_t divisor, Model& m, std::string& why, bool& ok) {
        if (!build_model(p, split, r, divisor, opt, m, why, error)) return false;
        const Structure& st = m.channels.front().structure;
        const bool smallest = !st.present() || (st.samples_x <= kMinStructureSide && st.samples_y <= kMinStructureSide);
        size = double(encode_model(m).size());
        ok = size <= limit || smallest;
        return true;
    };
    uint32_t divisor = first;
    bool ok = false;
    if (!fits(divisor, out, shift_why, ok)) return false;
    if (!ok) {
        // The smallest divisor that fits, as a scan up from `first` finds it where the size falls
        // with the divisor, in a few builds (a build of a 4096^2 example takes tens of seconds):
        // the raster's samples fall as 1 / divisor^2, so the first guess is where the first
        // build's size would meet the budget; then down while the divisor below fits too, or up
        // until one fits.
        divisor = std::max(first + 1, uint32_t(std::ceil(first * std::sqrt(size / limit))));
        if (!fits(divisor, out, shift_why, ok)) return false;
        while (ok && divisor - 1 > first) {
            Model below;
            std::string why;
            bool below_ok = false;
            if (!fits(divisor - 1, below, why, below_ok)) return false;
            if (!below_ok) break;
            out = std::move(below), shift_why = std::move(why), --divisor;
        }
        while (!ok)
            if (!fits(++divisor, out, shift_why, ok)) return false;
    }
    const Structure& st = out.channels.front().structure;
    if (st.present() && divisor > 1) {
        char text[160];
        std::snprintf(text, sizeof text, "structure raster every %u px (%ux%u samples), relative error %.3f", divisor,
                      st.samples_x, st.samples_y, double(st.relative_error));
        gave_up = text;
    }
    return true;
}

// The example as the texture statistics see it (texture_statistics.h): its display-referred
// luminance, each channel through the sRGB curve as an 8-bit image would store it, then Rec. 709
// weights (the statistics normalise the result).
std::vector<float> display_luminance(const float* pixels, size_t count, int channels) {
    auto encode = [](float v) {
        v = std::clamp(v, 0.0f, 1.0f);
        return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
    };
    std::vector<float> out(count);
    for (size_t i = 0; i < count; ++i) {
        const float* q = pixels + i * size_t(channels);
        out[i] = channels >= 3 ? luminance(encode(q[0]), encode(q[1]), encode(q[2])) : encode(q[0]);
    }
    return out;
}

// The candidates of `--structure auto` (docs/method.md, section 20) and the tolerance of the choice:
// the smallest r whose render's distance to the example is within kAutoTolerance of what
// structure gains over r = 0 from the best (at least kAutoFloor): as random as the example
// allows.
constexpr double kAutoCandidates[] = {0.0, 0.5, 0.8, 0.9, 0.95, 1.0};
constexpr double kAutoTolerance = 0.1, kAutoFloor = 0.005;

// Side of the candidates' renders: 2 example sides, within [128, 256] px.
int candidate_side(int w, int h) { return std::clamp(2 * std::max(w, h), 128, 256); }

double candidate_distance(const Model& model, const TextureStatistics& example, const std::vector<double>& scales,
                          uint32_t seed) {
    const int side = candidate_side(int(model.input_width), int(model.input_height));
    View view;
    EvalParams params;
    params.seed = seed;
    view.plan = prepare_eval(model, params);
    const uint32_t channels = view_channels(model, view);
    std::vector<float> pixels(size_t(side) * side * channels);
    // The fast engine: the same texture as the reference (within 1e-4 of sigma), the same bits on
    // every instruction-set path and thread count, so the choice is the same on every machine.
    render_fast(model, view, 0, 0, side, side, pixels.data());
    const std::vector<float> grey = display_luminance(pixels.data(), size_t(side) * side, int(channels));
    return statistics_distance(example, texture_statistics(grey, side, side, scales));
}

}  // namespace

uint64_t analysis_memory_estimate(int w, int h, int channels, const AnalysisOptions& opt) {
    const uint64_t pixels = uint64_t(std::max(w, 0)) * uint64_t(std::max(h, 0));
    const uint64_t window =
        uint64_t(std::min(std::max(w, 0), kStatisticsWindow)) * uint64_t(std::min(std::max(h, 0), kStatisticsWindow));
    uint64_t bytes = uint64_t(160) << 20;
    bytes += pixels * (48 + 8 * uint64_t(std::max(channels, 1)));
    if (opt.structure == kStructureAuto) bytes += window * 360 + pixels * 48;
    return bytes;
}

bool check_analysis_options(const AnalysisOptions& opt, std::string& error) {
    if (opt.cosines < 1 || opt.cosines > kMaxCosines)
        return fail(error, "cosines (J) must be in 1.." + std::to_string(kMaxCosines));
    if (opt.strata < 1 || opt.strata > kMaxStrata)
        return fail(error, "strata (L) must be in 1.." + std::to_string(kMaxStrata));
    if (opt.table_size < 1 || opt.table_size > 1024 || (opt.table_size & (opt.table_size - 1)))
        return fail(error, "table size must be a power of two in 1..1024");
    if (!(opt.delta_scale >= 0.01f && opt.delta_scale <= 100.0f))
        return fail(error, "delta scale must be in 0.01..100");
    if (!(opt.structure == kStructureAuto || (opt.structure >= 0.0 && opt.structure <= 1.0)))
        return fail(error, "structure proportion r must be in [0, 1] (or auto)");
    if (!(opt.histogram_strength == kHistogramAuto || (opt.histogram_strength >= 0.0 && opt.histogram_strength <= 1.0)))
        return fail(error, "histogram strength must be in [0, 1] (or auto)");
    if (!(opt.max_kb > 0.0 && opt.max_kb <= kMaxBudgetKb))
        return fail(error, "size budget (max KB) must be in (0, 1e6]");
    if (opt.colors < 1 || opt.colors > kMaxColors)
        return fail(error, "colours (K) must be in 1.." + std::to_string(kMaxColors));
    return true;
}

bool analyze(const Image& image, const AnalysisOptions& opt, Model& model, std::string& error, std::string* note_out,
             std::string* budget_out) {
    if (!check_input(image, opt, error)) return false;
    Prepared p;
    p.w = image.width, p.h = image.height;
    std::vector<float> y = luminance_of(image);
    double mean, var;
    mean_variance(y, mean, var);
    if (!(largest_variance(image, var) > 1e-12 * std::max(1.0, mean * mean)))
        return fail(error, "image is constant (zero energy): nothing to synthesise");
    p.variance = var;
    p.y0.resize(y.size());
    for (size_t i = 0; i < y.size(); ++i) p.y0[i] = float(y[i] - mean);

    p.n = analysis_block_size(p.w, p.h);
    Model& m = p.base;
    m.input_width = uint32_t(p.w);
    m.input_height = uint32_t(p.h);
    m.welch_block = uint32_t(p.n);
    m.table_size = opt.table_size;
    m.cosines = opt.cosines;
    m.strata_asked = opt.strata;
    m.delta_scale = opt.delta_scale;
    m.seed = opt.seed;
    m.source = opt.source;

    // The channels to synthesise: luminance, or the palette's index and coordinate (section 13).
    if (image.channels >= 3 && !opt.grey && !is_grey(image)) {
        PaletteSplit split = split_palette(image, opt.colors);
        if (opt.histogram) gaussianise_coordinate(split, image);
        m.palette = std::move(split.palette);
        p.note = split.note;
        // Supplement section 2: J cosines for the index, J/2 for the coordinate.
        Signal index{"I", std::move(split.index), {}, {}, opt.cosines};
        if (opt.histogram) index_luminance(m.palette, split.colour, index);
        p.signals.push_back(std::move(index));
        p.signals.push_back({"v", std::move(split.variation), {}, {}, std::max(1U, opt.cosines / 2)});
    } else {
        Signal s{"Y", std::move(y), {}, {}, opt.cosines};
        if (opt.histogram) {
            // Eq. M22: a grey channel is analysed Gaussianised and keeps the table back.
            Gaussianised g = gaussianise(s.values);
            s.original = std::move(s.values);
            s.values = std::move(g.values);
            s.histogram = std::move(g.table);
            choose_table_strength(p, s, g.few_levels, opt);
        }
        p.signals.push_back(std::move(s));
    }

    for (Signal& s : p.signals)
        if (s.corrected()) {
            if (s.original_psd.empty()) s.original_psd = mean_free_psd(s.original, p.w, p.h, p.n);
            double mean, var;
            mean_variance(s.values, mean, var);
            if (varies(mean, var)) s.values_psd = mean_free_psd(s.values, p.w, p.h, p.n);
        }
    // n_T depends on the luminance only: fitted once for every proportion and raster.
    if (opt.structure != 0.0 && p.variance > 0) p.turbulence = fit_turbulence(p.y0, p.w, p.h, p.n, p.variance, opt);
    std::string shift_why, gave_up;
    double r = opt.structure;
    if (opt.structure != kStructureAuto) {
        if (!build_budgeted(p, r, opt, model, shift_why, gave_up, error)) return false;
        model.choice = "r = " + format_number(r, 3) + " as asked" + (shift_why.empty() ? "" : "; " + shift_why);
    } else {
        // `--structure auto` (docs/method.md, section 20): each candidate's model rendered and
        // measured against the example by texture statistics; the smallest r within the
        // tolerance of the best.
        // The example's statistics by windows past 1024 px a side (bounded memory; the same
        // numbers below it).
        const std::vector<double> scales = statistics_scales(p.w, p.h);
        const TextureStatistics example = texture_statistics_windowed(
            display_luminance(image.pixels.data(), size_t(p.w) * p.h, image.channels), p.w, p.h, scales);
        constexpr size_t kCandidates = sizeof kAutoCandidates / sizeof kAutoCandidates[0];
        std::vector<Model> models(kCandidates);
        std::vector<std::string> whys(kCandidates), gave(kCandidates);
        double distance[kCandidates];
        for (size_t c = 0; c < kCandidates; ++c) {
            if (!build_budgeted(p, kAutoCandidates[c], opt, models[c], whys[c], gave[c], error)) return false;
            if (cancelled(opt, error)) return false;
            distance[c] = candidate_distance(models[c], example, scales, opt.seed);
        }
        const double best = *std::min_element(distance, distance + kCandidates);
        const double allowed = best + std::max(kAutoFloor, kAutoTolerance * (distance[0] - best));
        size_t pick = 0;
        while (distance[pick] > allowed) ++pick;
        r = kAutoCandidates[pick];
        model = std::move(models[pick]);
        shift_why = whys[pick], gave_up = gave[pick];
        std::string list;
        for (size_t c = 0; c < kCandidates; ++c)
            list += (c ? ", " : "") + format_number(distance[c], 3) + " at " + format_number(kAutoCandidates[c], 3);
        model.choice = "auto: r = " + format_number(r, 3) + ", the most random within " +
                       format_number(allowed - best, 3) + " of the best texture statistics (" + list + ")" +
                       (shift_why.empty() ? "" : "; " + shift_why);
    }
    // Only where the table was weakened at this r.
    if (p.table_strength < 1.0 && r < 1.0)
        model.choice += "; value table at " +
                        format_number(100.0 * (p.table_strength + (1.0 - p.table_strength) * r), 3) + "% (" +
                        format_number(100.0 * p.table_strength, 3) +
                        "% at r = 0: where the noise carries the example, the whole table would cost " +
                        format_number(p.whole_table_cost, 2) + " dB of spectrum, " + format_number(p.table_cost, 2) +
                        " dB at that strength)";
    if (note_out) *note_out = p.note;
    if (budget_out) {
        const double kb = double(encode_model(model).size()) / 1024.0;
        char text[160];
        if (kb > opt.max_kb)
            std::snprintf(text, sizeof text, "%.1f KB, over the %.6g KB budget", kb, opt.max_kb);
        else
            std::snprintf(text, sizeof text, "%.1f KB of the %.6g KB budget", kb, opt.max_kb);
        *budget_out = text;
        if (!gave_up.empty()) *budget_out += ": " + gave_up;
    }
    return true;
}

}  // namespace lrp
