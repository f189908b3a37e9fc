#include "scenes/framing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace raster {

SceneBounds scene_bounds(const Scene& scene) {
    SceneBounds b;
    // Over the vertices triangles use (an unused one does not count), the
    // same points as the triangles' corners.
    auto for_each_corner = [&](auto f) {
        for (const Mesh& mesh : scene.meshes())
            for (uint32_t v : mesh.indices) f(mesh.positions[v]);
    };
    if (scene.triangle_count() == 0) return b;
    glm::dvec3 lo(scene.meshes()[0].positions[scene.meshes()[0].indices[0]]), hi = lo;
    for_each_corner([&](const glm::vec3& p) {
        lo = glm::min(lo, glm::dvec3(p));
        hi = glm::max(hi, glm::dvec3(p));
    });
    const glm::dvec3 centre = (lo + hi) * 0.5;
    double radius2 = 0.0;
    for_each_corner([&](const glm::vec3& p) {
        glm::dvec3 d = glm::dvec3(p) - centre;
        radius2 = std::max(radius2, glm::dot(d, d));
    });
    b.empty = false;
    b.min = glm::vec3(lo);
    b.max = glm::vec3(hi);
    b.centre = glm::vec3(centre);
    // Rounded up, and measured from the rounded centre's neighbourhood, so
    // the float sphere still holds every vertex.
    double radius = std::sqrt(radius2) + glm::length(glm::dvec3(b.centre) - centre);
    b.radius = static_cast<float>(radius);
    if (static_cast<double>(b.radius) < radius) b.radius = std::nextafter(b.radius, INFINITY);
    if (!(b.radius > 0.0f)) b.radius = 1.0f;  // a single point: any size will do
    return b;
}

std::string scene_size_problem(const SceneBounds& bounds) {
    const double r = bounds.radius;
    if (bounds.empty || (r >= kMinSceneRadius && r <= kMaxSceneRadius)) return {};
    char line[160];
    std::snprintf(line, sizeof line,
                  "the scene's bounding sphere has radius %.9g, outside the range [%g, %g] that "
                  "automatic framing and float lighting support",
                  r, kMinSceneRadius, kMaxSceneRadius);
    return line;
}

float near_for(const SceneBounds& bounds) {
    return static_cast<float>(1e-3 * static_cast<double>(bounds.radius));
}

Scene::View automatic_view(const SceneBounds& bounds) {
    // focal = H on a square image: half the field of view has tan = 1/2, so a
    // sphere of radius r fits at distance r / sin = r * sqrt(5); 5% margin.
    const double distance = static_cast<double>(bounds.radius) * std::sqrt(5.0) * 1.05;
    Scene::View view;
    view.position = glm::vec3(glm::dvec3(bounds.centre) - glm::dvec3(0.0, 0.0, distance));
    view.rotation = rotation_from_angles(0.0f, 0.0f, 0.0f);  // the same bits as --yaw 0 --pitch 0 --roll 0
    view.focal_over_height = 1.0f;
    view.near = near_for(bounds);
    return view;
}

Light light_at(glm::vec3 position, const SceneBounds& bounds) {
    // SPEC's power falls off with r^2: P = pi * d^2 gives a surface facing the
    // light at the sphere's centre D = 1/4 whatever the scene's scale.
    double d = std::max<double>(glm::length(glm::dvec3(position) - glm::dvec3(bounds.centre)), bounds.radius);
    Light light;
    light.position = position;
    light.power = glm::vec3(static_cast<float>(M_PI * d * d));
    return light;
}

}  // namespace raster
