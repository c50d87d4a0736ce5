// SPDX-License-Identifier: BSD-3-Clause
// The view a render asks for, shared by `lrpnoise render` (options) and the OIIO plugin (REST
// arguments): one set of limits, one mapping to the evaluator's View, one set of `lrp:*`
// attributes in the image header (docs/plugin.md, docs/cli.md). Spellings are in view_text.h.
#pragma once

#include <OpenImageIO/paramlist.h>

#include <string>
#include <vector>

#include <lrp/evaluate.h>

#include "src/io/view_text.h"

namespace lrp {

// Limits of a view (each checked by its caller, which names the option or argument at fault).
constexpr long long kMaxSide = 1LL << 20;     // pixels per side
constexpr long long kMaxTile = 4096;          // plugin tile side
constexpr long long kMaxSeed = 4294967295LL;  // seeds are uint32
constexpr double kMaxTurbulence = 1.0e6;      // texture units

struct ViewRequest {
    long long width = 0, height = 0;
    double origin_x = 0, origin_y = 0;
    double scale = 1;     // texture units per pixel
    long long seed = -1;  // -1: the model's default seed
    Layer layer = Layer::All;
    double turbulence = 0;  // sigma, texture units
    Filter filter = Filter::Box;
};

inline bool valid_side(long long side) { return side >= 1 && side <= kMaxSide; }
inline bool valid_seed(long long seed) { return seed >= 0 && seed <= kMaxSeed; }
inline bool valid_scale(double scale) { return scale > 0 && scale <= kMaxTextureCoordinate; }
inline bool valid_turbulence(double sigma) { return sigma >= 0 && sigma <= kMaxTurbulence; }
// The view's texture coordinates stay within kMaxTextureCoordinate.
bool within_reach(const ViewRequest& request);

// What `request` asks the evaluator for, the footprint aside: its seed (or the model's), layer
// and turbulence.
EvalParams view_params(const Model& model, const ViewRequest& request);

// The evaluator's view of `request` for `model`: view_params(), the filter's footprint
// (eq. M20) prepared.
View make_view(const Model& model, const ViewRequest& request);

// Views of `request` whose pixels are pixel_scales[l] = (sx, sy) times wider than the request's
// (a MIP chain), prepared in one call (one FFT of the structure's period for the chain).
struct PixelScale {
    double x = 1, y = 1;
};
std::vector<View> make_views(const Model& model, const ViewRequest& request,
                             const std::vector<PixelScale>& pixel_scales);

// The header attributes that say which texture an image holds: software, the model (lrp:model_id,
// which is `model_id` = model_identity(model), lrp:source and its analysis), the view (lrp:seed,
// lrp:seed_text, lrp:origin, lrp:scale, lrp:layer, lrp:turbulence, lrp:filter).
void add_view_attributes(OIIO::ParamValueList& attributes, const Model& model, const std::string& model_id,
                         const ViewRequest& request, uint32_t seed);

}  // namespace lrp
