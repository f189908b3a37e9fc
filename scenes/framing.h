// Automatic framing, for every scene (glTF or built-in): the bounding
// sphere, the view that fits it, a near plane and a light scaled to it, and
// the range of scene sizes that framing (and the float lighting of the
// kernels) supports. See docs/architecture.md "Framing".
#pragma once

#include <string>

#include <glm/glm.hpp>

#include "core/scene.h"

namespace raster {

// Renderer-world bounds of a scene's vertices and the bounding sphere used
// for automatic framing (centre of the box, radius to the farthest vertex).
struct SceneBounds {
    bool empty = true;
    glm::vec3 min{0.0f}, max{0.0f};
    glm::vec3 centre{0.0f};
    float radius = 1.0f;
};
SceneBounds scene_bounds(const Scene& scene);

// Bounding-sphere radii that frame correctly. The kernels light in float:
// with the light at the automatic camera, r^2 (light to surface, between
// 1.8 and 11.2 radius^2) must stay far above the light's near bound
// (core/lighting.h: kMinLightDistance2 = 1e-20) and
// finite, P = pi d^2 (d ~ 2.35 radius) finite, and P / (4 pi r^2) a normal
// float. The lower limit keeps r^2 >= 1.8e-18, 180x above that bound; the
// upper keeps 1 / (4 pi r^2) >= 7e-37, 60x above FLT_MIN (P <= 1.8e35).
inline constexpr double kMinSceneRadius = 1e-9;
inline constexpr double kMaxSceneRadius = 1e17;

// Empty when the scene's size is in range (or it has no vertices), else one
// line naming its radius and the range.
std::string scene_size_problem(const SceneBounds& bounds);

// The near plane for a scene: 1e-3 of its radius (SPEC's default for a
// unit-sized scene), far nearer than any of it is to the automatic camera
// (1.35 radius), and a normal float over the whole range above.
float near_for(const SceneBounds& bounds);

// The view automatic framing proposes: identity rotation, camera on the -z
// side of the bounding sphere so that it fits a square image with focal = H,
// near plane near_for(bounds).
Scene::View automatic_view(const SceneBounds& bounds);
// A light at `position` with power pi d^2 (d: its distance to the sphere's
// centre, at least the radius), computed in double, so the lighting is the
// same at every scale. Its power is not finite only when `position` is
// beyond ~1e19 from the scene; callers check.
Light light_at(glm::vec3 position, const SceneBounds& bounds);

}  // namespace raster
