// SPDX-License-Identifier: BSD-3-Clause
#include "tests/support/golden.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <tuple>

#include "src/core/hash.h"

namespace lrp::test {

namespace {

constexpr float kFootprints[] = {0.0f, 1.0f, 3.0f, 12.0f, 40.0f};
constexpr const char* kLayers[] = {"noise", "structure", "structure+shift", "all"};

// A uniform double in [0, 1) from the hash of (index, stream).
double uniform(uint32_t index, uint32_t stream) { return hash_unit(hash_u32(hash_u32(index * 2654435761U) + stream)); }

// A coordinate: half the points within 1000 units of the origin, the rest log-uniform up to 1e7,
// either sign.
double coordinate(uint32_t index, uint32_t stream) {
    const double u = uniform(index, stream), v = uniform(index, stream + 1);
    const double magnitude = u < 0.5 ? 1000.0 * (2.0 * u) : std::pow(10.0, 3.0 + 4.0 * (2.0 * u - 1.0));
    return (v < 0.5 ? -1.0 : 1.0) * magnitude + (v - 0.5) * 0.37;
}

}  // namespace

const std::vector<std::string>& golden_models() {
    // The first six cover the method; the last four stress the contract (tests/ref/README.md).
    static const std::vector<std::string> names = {
        "grey_r0",    "grey_r03_turbulence", "colour_r03",  "grey_hist_auto",           "colour_hist_auto",
        "lattice_r1", "grey_steep_table",    "grey_skewed", "colour_tables_turbulence", "shift_large"};
    return names;
}

std::vector<GoldenPoint> golden_points(const Model& model, int count) {
    const bool turbulence = !model.turbulence.strata.empty();
    std::vector<GoldenPoint> points(count);
    for (int i = 0; i < count; ++i) {
        GoldenPoint& p = points[i];
        p.layer = Layer(i % 4);
        p.footprint = kFootprints[(i / 4) % 5];
        p.turbulence = turbulence && (i / 20) % 2 ? 5.0f : 0.0f;
        p.x = coordinate(uint32_t(i), 1), p.y = coordinate(uint32_t(i), 3);
    }
    return points;
}

const EvalPlan& PlanCache::get(uint32_t seed, const GoldenPoint& p) {
    const auto key = std::make_tuple(seed, int(p.layer), p.footprint, p.turbulence);
    auto it = plans_.find(key);
    if (it == plans_.end())
        it =
            plans_
                .emplace(key, prepare_eval(model_, EvalParams{seed, p.layer, p.turbulence, {p.footprint, p.footprint}}))
                .first;
    return it->second;
}

void evaluate_golden(const Model& model, uint32_t seed, std::vector<GoldenPoint>& points) {
    PlanCache plans(model);
    for (GoldenPoint& p : points) {
        p.out.resize(model.output_channels());
        evaluate(model, plans.get(seed, p), p.x, p.y, p.out.data(), &p.height);
    }
}

std::string format_golden(const GoldenFile& f, const std::string& model_name) {
    std::string s = "# lrpnoise golden vectors of the reference evaluator (tests/ref/README.md)\n";
    s += "# model " + model_name + " id " + f.model_id + " seed " + std::to_string(f.seed) + "\n";
    s += "layer,footprint,turbulence,x,y,out...,height,dx,dy\n";
    char buf[160];
    for (const GoldenPoint& p : f.points) {
        s += kLayers[int(p.layer)];
        std::snprintf(buf, sizeof buf, ",%.9g,%.9g,%.17g,%.17g", double(p.footprint), double(p.turbulence), p.x, p.y);
        s += buf;
        for (float v : p.out) std::snprintf(buf, sizeof buf, ",%.9g", double(v)), s += buf;
        std::snprintf(buf, sizeof buf, ",%.9g,%.9g,%.9g\n", double(p.height.height), double(p.height.dx),
                      double(p.height.dy));
        s += buf;
    }
    return s;
}

bool parse_golden(const std::string& text, GoldenFile& f, std::string& error) {
    std::istringstream in(text);
    std::string line;
    int number = 0;
    f = GoldenFile{};
    while (std::getline(in, line)) {
        ++number;
        if (line.rfind("# model ", 0) == 0) {
            std::istringstream h(line.substr(8));
            std::string name, id_word, seed_word;
            h >> name >> id_word >> f.model_id >> seed_word >> f.seed;
            continue;
        }
        if (line.empty() || line[0] == '#' || line.rfind("layer,", 0) == 0) continue;
        std::vector<std::string> cells;
        std::stringstream cs(line);
        for (std::string cell; std::getline(cs, cell, ',');) cells.push_back(cell);
        GoldenPoint p;
        int layer = -1;
        for (int l = 0; l < 4; ++l)
            if (!cells.empty() && cells[0] == kLayers[l]) layer = l;
        if (layer < 0 || cells.size() < 9) return error = "line " + std::to_string(number) + ": malformed", false;
        p.layer = Layer(layer);
        p.footprint = std::stof(cells[1]), p.turbulence = std::stof(cells[2]);
        p.x = std::stod(cells[3]), p.y = std::stod(cells[4]);
        for (size_t c = 5; c + 3 < cells.size(); ++c) p.out.push_back(std::stof(cells[c]));
        p.height = {std::stof(cells[cells.size() - 3]), std::stof(cells[cells.size() - 2]), std::stof(cells.back())};
        f.points.push_back(std::move(p));
    }
    if (f.model_id.empty() || f.points.empty()) return error = "no model line or no points", false;
    return true;
}

}  // namespace lrp::test
