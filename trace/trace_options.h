// SPDX-License-Identifier: BSD-3-Clause
// What one frame of `lrpnoise trace` is asked for (docs/trace.md): its size and samples, the
// texture's placement, the camera, the turntable, the material, the lights and the AOVs.
#pragma once

namespace lrp::trace {

enum class Mapping { Uv, Triplanar, Object };
enum class Material { Lambert, Ggx };
enum class Environment { Constant, Sky };
enum class Projection { Perspective, Orthographic };

struct TraceOptions {
    int width = 960, height = 540, spp = 16;
    // Texture placement: texture units per UV unit (uv) or per object unit (object, triplanar);
    // 0: automatic (texture_scale_for()).
    Mapping mapping = Mapping::Uv;
    double texture_scale = 0;
    bool filter = true;  // footprints from ray differentials; false: point samples
    double bump = 0;     // height units per texture unit, as `render --bump-scale`; 0: no bump
    // Camera, looking at the centre of the mesh's bounds: degrees, world units (0: framed).
    Projection projection = Projection::Perspective;
    double fov = 30, distance = 0, elevation = 20, azimuth = 30, ortho_height = 0;
    // Turntable: frame f of n (1-based) turns by 360 (f - 1) / n degrees; with orbit_object the
    // key light turns with the camera, which is the object turning under fixed light.
    int frame = 1, frames = 1;
    bool orbit_object = true;
    Material material = Material::Lambert;
    double roughness = 0.4;
    double light_intensity = 3, light_angle = 3, light_elevation = 45, light_azimuth = -40;
    Environment environment = Environment::Sky;
    double environment_intensity = 0.35;
    bool aov_albedo = false, aov_normal = false, aov_depth = false, aov_uv = false, aov_height = false;
};

}  // namespace lrp::trace
