// SPDX-License-Identifier: BSD-3-Clause
#include "src/io/view_spec.h"

#include <cmath>
#include <vector>

namespace lrp {

bool within_reach(const ViewRequest& r) {
    const double reach =
        std::max(std::fabs(r.origin_x) + double(r.width) * r.scale, std::fabs(r.origin_y) + double(r.height) * r.scale);
    return reach <= kMaxTextureCoordinate;
}

EvalParams view_params(const Model& model, const ViewRequest& r) {
    EvalParams params;
    params.seed = r.seed >= 0 ? uint32_t(r.seed) : model.seed;
    params.layer = r.layer;
    params.turbulence = float(r.turbulence + 0.0);  // -0 is 0
    return params;
}

std::vector<View> make_views(const Model& model, const ViewRequest& r, const std::vector<PixelScale>& scales) {
    const EvalParams params = view_params(model, r);
    std::vector<View> views(scales.size());
    std::vector<Footprint> footprints;
    for (size_t l = 0; l < scales.size(); ++l) {
        View& v = views[l];
        v.origin_x = r.origin_x, v.origin_y = r.origin_y;
        v.scale_x = r.scale * scales[l].x, v.scale_y = r.scale * scales[l].y;
        footprints.push_back(r.filter == Filter::Box ? pixel_footprint(v.scale_x, v.scale_y) : Footprint{});
    }
    std::vector<EvalPlan> plans = prepare_evals(model, params, footprints);
    for (size_t l = 0; l < scales.size(); ++l) views[l].plan = std::move(plans[l]);
    return views;
}

View make_view(const Model& model, const ViewRequest& request) { return make_views(model, request, {PixelScale{}})[0]; }

void add_view_attributes(OIIO::ParamValueList& a, const Model& model, const std::string& model_id, const ViewRequest& r,
                         uint32_t seed) {
    a.attribute("software", "lrpnoise " LRP_VERSION);
    a.attribute("lrp:model_id", model_id);
    a.attribute("lrp:source", model.source);
    a.attribute("lrp:cosines", int(model.cosines));
    a.attribute("lrp:strata", int(model.channels[0].strata.size()));
    a.attribute("lrp:welch_block", int(model.welch_block));
    a.attribute("lrp:structure", model.channels[0].structure.proportion);
    std::string deltas;
    for (const Stratum& st : model.channels[0].strata) deltas += (deltas.empty() ? "" : ",") + std::to_string(st.delta);
    a.attribute("lrp:delta", deltas);
    a.attribute("lrp:seed", int(seed));  // as int32 bits; lrp:seed_text is exact
    a.attribute("lrp:seed_text", std::to_string(seed));
    const double origin[2] = {r.origin_x, r.origin_y};
    a.attribute("lrp:origin", OIIO::TypeDesc(OIIO::TypeDesc::DOUBLE, 2), origin);
    a.attribute("lrp:scale", OIIO::TypeDesc::DOUBLE, &r.scale);
    a.attribute("lrp:layer", layer_name(r.layer));
    a.attribute("lrp:turbulence", float(r.turbulence + 0.0));
    a.attribute("lrp:filter", filter_name(r.filter));
}

}  // namespace lrp
