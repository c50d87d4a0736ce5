// SPDX-License-Identifier: BSD-3-Clause
// The spectral model: everything evaluation needs, nothing of the input image. Plain tables of
// floats, so the GLSL and OSL mirrors upload them unchanged. File layout: docs/model-format.md.
// Implemented in src/core/ (model.cpp: validation; model_file.cpp: the .lrp file).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace lrp {

// Channels a model may have (validate_model); every per-channel array of the evaluator has this
// many slots.
constexpr uint32_t kMaxChannels = 4;
// Strata a channel may have: a view's skip mask is one bit per stratum of a uint64_t.
constexpr uint32_t kMaxChannelStrata = 64;

// ---- Limits of a model, what `analyze` can produce (validate_model; docs/model-format.md). They
// bound what one pixel costs whatever the file says: a channel sums at most kMaxModelCosines
// random-phase cosines (J) in each of its 4 window cells, the turbulence at most
// kMaxTurbulenceCosines, and the structure is 16 samples per shifted copy (at most 4 copies), so a
// pixel evaluates at most 4 (kMaxChannels (kMaxModelCosines + 16) + kMaxTurbulenceCosines) terms;
// a channel's structure holds at most kMaxStructureSamples samples.
constexpr uint32_t kMaxModelCosines = 1024;
constexpr uint32_t kMaxTurbulenceCosines = 64;
constexpr uint64_t kMaxStructureSamples = uint64_t(1) << 22;
constexpr uint32_t kMinStructureSide = 8, kMaxStructureSide = 2048;  // samples per axis
constexpr uint32_t kMaxTableSize = 1024;                             // pre-sampled frequencies per cosine
// Values are scene-linear and at most kMaxValue in magnitude (means, amplitudes, palette
// entries; variances and energies at most kMaxValue^2): an HDR example's brightest pixels are
// ~1e5, and with this bound no sum or square of a pixel's terms overflows a float (fuzzing found
// a valid-looking amplitude of 4e30 that made filtered colours NaN).
constexpr float kMaxValue = 1.0e9f;
// Colours a palette may have.
constexpr uint32_t kMaxPaletteColours = 16;
// Channel names are EXR channel names: 1..kMaxChannelName printable ASCII bytes, unique.
constexpr size_t kMaxChannelName = 32;

// One stratum S of the random-phase noise (docs/method.md, "Strata"): a set of frequency bins of
// roughly equal energy, evaluated on its own grid of cells of side `delta`.
struct Stratum {
    float delta = 0;           // cell side Delta_S, texture units (1 unit = 1 input pixel)
    uint32_t first = 0;        // index of its first cosine (sub-stratum) in Channel tables
    uint32_t count = 0;        // J_S: cosines per local noise, one per sub-stratum
    uint32_t bins = 0;         // |S|: half-plane frequency bins of the Welch PSD it covers
    float effective_bins = 0;  // |S|_eff = (sum e)^2 / sum e^2: bins its energy really covers
    float energy = 0;          // variance it carries (sum of its bins' PSD)
};

// The structure n_R of one channel (docs/method.md, sections 10-11): the structure image, the
// part R of the example's spectrum whose phases are kept, as samples over one period of the
// example (its size), read by Catmull-Rom interpolation (eq. M11). Sample (i, j) of a
// samples_x x samples_y raster sits at texture position (0.5 + i W / samples_x,
// 0.5 + j H / samples_y): the example's texel centres when the counts equal its size.
struct Structure {
    float proportion = 0;       // r asked: share of the energy in R
    float energy = 0;           // variance of the structure image (energy of R)
    float region_fraction = 0;  // |R| / (W H): share of the spectrum's bins in R
    // RMS(raster read at the texel centres - structure image) / RMS(structure image): 0 for a
    // raster of the example's size, what a coarser raster (a size budget) gives up otherwise.
    float relative_error = 0;
    uint32_t samples_x = 0, samples_y = 0;
    std::vector<float> samples;  // row-major, without the mean
    // The values the samples take, increasing, at most 256: the file stores each sample as its
    // 8-bit index (docs/model-format.md). The distinct values themselves where there are so few
    // (an 8-bit grey example, a palette's index: exact), else the levels of a Lloyd-Max quantiser.
    std::vector<float> levels;

    bool present() const { return !samples.empty(); }
};

// Random shifting (docs/method.md, section 12, eq. M12): the plane is cut into rows of cells, each
// row's cells offset along x by its stagger; a cell shows the structure displaced so that it reads
// the example inside its borders, by a whole number of lattice vectors when the example has a
// lattice (bricks, tiles, planks), so that neighbouring copies line up. With a lattice along the
// axes the cells are whole numbers of its periods, their borders where the example's repeats
// differ least (the mortar, the joints), and the stagger follows the lattice, so seams fall
// between features, not across them. Shared by every channel, so the copies of a colour model's
// index and coordinate agree.
struct ShiftGrid {
    float cell_x = 0, cell_y = 0;      // a cell's sides, texture units; 0 in a model without structure
    float origin_x = 0, origin_y = 0;  // rows start at origin_y + k cell_y; a row's cells at
                                       // origin_x + its stagger + k cell_x
    float shear = 0;                   // a row's stagger: row shear (mod cell_x), plus ...
    float quantum = 0;                 // ... a random share of cell_x, in whole multiples of this (0: any)
    float fade_x = 0, fade_y = 0;      // the cross-fade's band, a share of the cell, in (0, 1]
    // The correlation of neighbouring copies in the fades across x and across y, in [0, 1]: the
    // cross-fade keeps the variance of copies that correlate this much (eq. M12b).
    float correlation_x = 0, correlation_y = 0;
    uint32_t lattice_rank = 0;  // 0: none, 1: (ax, ay), 2: (ax, ay) and (bx, by)
    float lattice[4] = {};      // ax, ay, bx, by, texture units

    bool present() const { return cell_x > 0; }
};

// A monotone map from the Gaussian space a channel is synthesised in to the example's values
// (docs/method.md, section 18, eq. M22): the value at z interpolates y (monotone cubic) at
// y.size() knots evenly spaced on [z_lo, z_hi], and is y.front() / y.back() beyond. Empty: the
// identity (a model analysed with `--histogram off`).
struct ValueTable {
    float z_lo = 0, z_hi = 0;
    std::vector<float> y;

    bool present() const { return !y.empty(); }
};
// Knots of the tables `analyze` makes, and the most a table may have (validate_model).
constexpr uint32_t kValueTableKnots = 256;
constexpr uint32_t kMaxValueTableKnots = 4096;
// Largest |z| of a table's domain: Phi(-40) is far below any share of pixels.
constexpr float kMaxValueTableZ = 40.0f;

// One scalar channel: mean + structure + random-phase noise, mapped through `histogram`.
struct Channel {
    std::string name;    // "Y" for luminance
    float mean = 0;      // added to the noise: the input's mean, scene-linear
    float variance = 0;  // the input's variance = structure + strata energies
    Structure structure;
    std::vector<Stratum> strata;   // random phase: disjoint, in decreasing PSD order
    std::vector<float> amplitude;  // per cosine: A_k = sqrt(2 E_k), E_k its sub-stratum energy
    // Per cosine, `table_size` pre-sampled frequencies (fx, fy) in cycles per texture unit,
    // drawn in proportion to the PSD inside the sub-stratum: frequency[(k * table_size + m) * 2].
    std::vector<float> frequency;
    // The example's value distribution (eq. M22): the output is histogram(mean + noise). Grey
    // channels only; a palette's coordinate has one table per colour instead.
    ValueTable histogram;
};

// The principal-variation colour space (supplement section 2; Vanhoey et al. 2013): K dominant
// colours D_k, each with a principal variation V_k, sorted by increasing luminance. A colour
// model renders D_k + v V_k, k chosen by thresholding the index channel (docs/method.md, 13).
struct Palette {
    std::vector<float> colour;        // K x 3: D_k, scene-linear RGB
    std::vector<float> variation;     // K x 3: V_k, so that v has unit variance inside cluster k
    std::vector<float> v_min, v_max;  // K: the range of v the cluster showed (0.5 / 99.5 %)
    std::vector<float> index_value;   // K: I(k), the value the index channel takes for colour k
    std::vector<float> threshold;     // K - 1: colour k where threshold[k-1] < I <= threshold[k]
    std::vector<float> share;         // K: the share of the example's pixels in cluster k
    // K tables (eq. M22): colour k shows D_k + coordinate[k](v) V_k, v synthesised Gaussian;
    // empty: D_k + clamp(v, v_min_k, v_max_k) V_k (`--histogram off`).
    std::vector<ValueTable> coordinate;

    size_t size() const { return v_min.size(); }
    bool present() const { return !v_min.empty(); }
};

struct Model {
    static constexpr uint32_t kFormatVersion = 2;

    uint32_t input_width = 0;  // size of the analysed example, pixels
    uint32_t input_height = 0;
    uint32_t welch_block = 0;   // N: side of the Welch blocks; bins are 1/N apart
    uint32_t table_size = 0;    // M: frequencies per sub-stratum, a power of two
    uint32_t cosines = 0;       // J asked for (per channel)
    uint32_t strata_asked = 0;  // L asked for
    float delta_scale = 1;      // factor applied to the Delta rule at analysis (fig. 9-11)
    uint32_t seed = 0;          // default render seed
    std::string source;         // file name of the example (no directory), for `info`
    // What `analyze` chose for the example and why (`--structure auto`: r, the shift cell, the
    // lattice), one line for `info`; informative, as `source`.
    std::string choice;
    // Grey: one channel "Y". Colour: channel 0 "I" (the palette index, J cosines) and channel 1
    // "v" (the coordinate along the variation, J/2 cosines), and a palette.
    std::vector<Channel> channels;
    Palette palette;
    // n_T of the turbulence (docs/method.md, section 12): unit-variance random-phase noise from
    // the strongest third of the spectrum; its strata and tables only (no mean, no structure).
    // Empty in a model without structure (turbulence only moves n_R).
    Channel turbulence;
    ShiftGrid shift;  // present exactly when a channel has a structure

    float bin_width() const { return welch_block ? 1.0f / float(welch_block) : 0.0f; }
    // Channels of a rendered image: 3 (R, G, B) for a colour model, else one per channel.
    uint32_t output_channels() const { return palette.present() ? 3U : uint32_t(channels.size()); }
    std::vector<std::string> output_names() const;
    uint32_t table_bits() const;  // log2(table_size)
};

// Checks every invariant that evaluation relies on (sizes, ranges, finiteness, contiguity).
// Returns false and sets `error` to one sentence naming the first violation.
bool validate_model(const Model& model, std::string& error);

// ---- The .lrp file: a fixed binary prologue, a JSON header describing the model, and a payload of
// little-endian float32 tables; a CRC-32 covers header and payload (docs/model-format.md).

// Serialises `model` (which must validate) into the bytes of a .lrp file.
std::string encode_model(const Model& model);

// Parses and validates the bytes of a .lrp file. On failure returns false and sets `error` to
// one sentence saying what is wrong (the caller prefixes the file name).
bool decode_model(const std::string& bytes, Model& model, std::string& error);

// The model's identity: CRC-32 of its encoding, 8 hex digits (the checksum a file of this format
// version stores). Two models with the same identity render the same texture.
std::string model_identity(const Model& model);

// Which side of a failed read was at fault: the file (missing, not a regular file, unreadable)
// or what it holds (too large to be a model, not a valid model). A host that maps errors to
// kinds (the Python binding: OSError, ValueError) asks for it; the message says the same.
enum class ReadFault { None, File, Contents };

// File wrappers: errors are "PATH: what is wrong". read_model reads regular files only, and sets
// `fault` (if given) on failure; write_model writes then renames, so PATH holds the old file or
// the whole new one.
bool read_model(const std::string& path, Model& model, std::string& error, ReadFault* fault = nullptr);
bool write_model(const std::string& path, const Model& model, std::string& error);

}  // namespace lrp
