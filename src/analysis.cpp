// SPDX-License-Identifier: BSD-3-Clause
#include "analysis.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "palette.h"
#include "strata.h"
#include "structure.h"
#include "welch.h"
#include "window.h"

namespace lrp {

namespace {

bool fail(std::string& error, std::string msg) {
    error = std::move(msg);
    return false;
}

// Rec. 709 / sRGB primaries luminance of linear RGB.
std::vector<float> luminance(const Image& im) {
    std::vector<float> y(size_t(im.width) * im.height);
    for (size_t i = 0; i < y.size(); ++i) {
        const float* p = &im.pixels[i * im.channels];
        y[i] = im.channels >= 3 ? 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2] : p[0];
    }
    return y;
}

// Welch PSD of the example, normalised to carry its whole variance (docs/method.md, "Energy").
// Blocks of side N miss the energy of scales larger than N: with the image mean removed, that
// energy sits in the DC bin; it is moved to the 8 bins around DC, in proportion to their PSD.
std::vector<double> example_psd(const std::vector<float>& y, int w, int h, int n, double variance) {
    WelchOptions opt;
    opt.block = n;
    opt.stride = std::max(1, n / 4);
    opt.block_mean = false;
    opt.cover_edges = true;
    std::vector<double> psd = welch_psd(y.data(), w, h, opt);
    double sum = std::accumulate(psd.begin(), psd.end(), 0.0);
    if (sum > 0)
        for (double& p : psd) p *= variance / sum;
    const int ring[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, -1}, {1, -1}, {-1, 1}};
    auto at = [&](int kx, int ky) -> double& {
        return psd[size_t((ky + n) % n) * n + size_t((kx + n) % n)];
    };
    double ring_sum = 0;
    for (auto& r : ring) ring_sum += at(r[0], r[1]);
    const double dc = psd[0];
    psd[0] = 0;
    for (auto& r : ring) at(r[0], r[1]) += ring_sum > 0 ? dc * at(r[0], r[1]) / ring_sum : dc / 8;
    return psd;
}

// Half-plane bins of a PSD in decreasing PSD order (ties in scan order: deterministic).
std::vector<SpectralBin> sorted_bins(const std::vector<double>& psd, int n) {
    std::vector<SpectralBin> bins = half_plane_bins(psd, n);
    std::stable_sort(bins.begin(), bins.end(),
                     [](const SpectralBin& a, const SpectralBin& b) { return a.psd > b.psd; });
    return bins;
}

// Random-phase pre-processing (paper section 4.4): strata, budget, sub-strata, amplitudes (M3),
// frequency tables and Delta (M5, M6), appended to `ch`.
void build_random_phase(const std::vector<SpectralBin>& bins, uint32_t strata_count,
                        uint32_t cosines, int n, const AnalysisOptions& opt, Channel& ch) {
    std::vector<std::vector<uint32_t>> strata = split_strata(bins, int(strata_count));
    std::vector<size_t> sizes;
    for (const auto& s : strata) sizes.push_back(s.size());
    std::vector<uint32_t> counts = allocate_cosines(sizes, cosines);
    for (size_t s = 0; s < strata.size(); ++s) {
        if (counts[s] == 0) continue;
        std::vector<std::vector<uint32_t>> clusters =
            cluster_substrata(bins, strata[s], int(counts[s]));
        Stratum st;
        st.first = uint32_t(ch.amplitude.size());
        st.count = uint32_t(clusters.size());
        st.bins = uint32_t(strata[s].size());
        // Effective support of the stratum's energy (participation ratio, M6): the cosines are
        // drawn in proportion to the PSD, so they crowd where the energy is, not over |S|.
        double e1 = 0, e2 = 0;
        for (uint32_t b : strata[s]) e1 += bins[b].energy, e2 += bins[b].energy * bins[b].energy;
        st.effective_bins = e2 > 0 ? float(e1 * e1 / e2) : float(st.bins);
        st.delta = stratum_delta(n, st.count, st.effective_bins, opt.delta_scale);
        double energy = 0;
        for (const auto& c : clusters) {
            double e = 0;
            for (uint32_t b : c) e += bins[b].energy;
            energy += e;
            // One cosine per sub-stratum per cell with random phase has variance A^2 / 2 = E_k;
            // with sum_i w_i^2 = 1 this is eq. (6) pointwise (eq. M3).
            ch.amplitude.push_back(float(std::sqrt(2.0 * e)));
            sample_frequencies(bins, c, opt.table_size, ch.frequency);
        }
        st.energy = float(energy);
        ch.strata.push_back(st);
    }
}

// One scalar channel (docs/method.md, sections 3-12): mean, structure with r J cosines per
// block, random phase with the rest. A constant channel (possible for a palette's index or
// coordinate) keeps only its mean.
bool analyze_channel(const std::vector<float>& values, int w, int h, const std::string& name,
                     uint32_t cosines, const AnalysisOptions& opt, int n, Channel& ch,
                     std::string& error) {
    ch.name = name;
    double mean = 0, var = 0;
    for (float v : values) mean += v;
    mean /= double(values.size());
    for (float v : values) var += (v - mean) * (v - mean);
    var /= double(values.size());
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
        std::vector<SpectralBin> bins =
            sorted_bins(example_psd(*residual, w, h, n, residual_var), n);
        build_random_phase(bins, opt.strata, j_noise, n, opt, ch);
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

}  // namespace

int analysis_block_size(int width, int height) {
    int side = std::min(width, height) / 2;
    int n = 8;
    while (n * 2 <= side && n < 1024) n *= 2;
    return n;
}

float stratum_delta(int n, uint32_t cosines, double effective_bins, float delta_scale) {
    // Eq. M5: the window's equivalent bandwidth 1 / (c^4 Delta^2) equals the frequency area that
    // one cosine stands for, |S|_eff / (J_S N^2), where c = integral of the 1D window in cells.
    static const double c = window_integral();
    double d = delta_scale * n * std::sqrt(double(cosines) / std::max(effective_bins, 1.0)) /
               (c * c);
    return float(std::clamp(d, 2.0, double(n)));
}

bool analyze(const Image& image, const AnalysisOptions& opt, Model& model, std::string& error,
             std::string* note_out) {
    std::string note;
    if (image.width < kMinInputSide || image.height < kMinInputSide)
        return fail(error, "image is " + std::to_string(image.width) + "x" +
                               std::to_string(image.height) + ", smaller than the minimum " +
                               std::to_string(kMinInputSide) + "x" +
                               std::to_string(kMinInputSide));
    if (image.channels < 1 || image.pixels.size() != size_t(image.width) * image.height *
                                                         size_t(image.channels))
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
            return fail(error, "pixel (" + std::to_string((i / image.channels) % image.width) +
                                   ", " +
                                   std::to_string((i / image.channels) / image.width) +
                                   ") is NaN or infinite");

    const int w = image.width, h = image.height;
    std::vector<float> y = luminance(image);
    double mean = 0, var = 0;
    for (float v : y) mean += v;
    mean /= double(y.size());
    for (float v : y) var += (v - mean) * (v - mean);
    var /= double(y.size());
    double spread = var;  // a colour image may vary in colour at constant luminance
    for (int c = 0; c < std::min(image.channels, 3); ++c) {
        double cm = 0, cv = 0;
        for (size_t i = 0; i < y.size(); ++i) cm += image.pixels[i * image.channels + c];
        cm /= double(y.size());
        for (size_t i = 0; i < y.size(); ++i) {
            const double d = image.pixels[i * image.channels + c] - cm;
            cv += d * d;
        }
        spread = std::max(spread, cv / double(y.size()));
    }
    if (!(spread > 1e-12 * std::max(1.0, mean * mean)))
        return fail(error, "image is constant (zero energy): nothing to synthesise");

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

    // The channels to synthesise: luminance, or the palette's index and coordinate (section 14).
    struct Signal {
        std::string name;
        std::vector<float> values;
        uint32_t cosines;
    };
    std::vector<Signal> signals;
    const bool colour = image.channels >= 3 && !opt.grey && !is_grey(image);
    if (colour) {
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
        if (!analyze_channel(sig.values, w, h, sig.name, sig.cosines, opt, n, ch, error))
            return false;
        m.channels.push_back(std::move(ch));
    }

    // Turbulence n_T (eq. M13): the strongest third of the whole spectrum, 3 strata x 4 cosines,
    // scaled to unit variance so that sigma is in texture units. It only moves n_R, so a model
    // without structure does not carry it.
    bool any_structure = false;
    for (const Channel& ch : m.channels) any_structure = any_structure || ch.structure.present();
    if (any_structure && var > 0) {
        std::vector<float> y0 = luminance(image);
        for (float& v : y0) v = float(v - mean);
        std::vector<SpectralBin> bins = sorted_bins(example_psd(y0, w, h, n, var), n);
        double third = 0, cumulative = 0;
        for (const SpectralBin& b : bins) third += b.energy / 3.0;
        size_t keep = 0;
        while (keep < bins.size() && cumulative < third) cumulative += bins[keep++].energy;
        bins.resize(std::max<size_t>(keep, 1));
        for (SpectralBin& b : bins) b.energy /= cumulative, b.psd /= cumulative;
        m.turbulence.name = "turbulence";
        m.turbulence.variance = 1.0f;
        build_random_phase(bins, 3, 12, n, opt, m.turbulence);
    }
    if (!validate_model(m, error)) return fail(error, "analysis made an invalid model: " + error);
    model = std::move(m);
    if (note_out) *note_out = note;
    return true;
}

}  // namespace lrp
