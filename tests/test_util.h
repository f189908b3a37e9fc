// Small helpers shared by the tests: scenes built in code and renders.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/reference.h"
#include "core/scene.h"

namespace raster::test {

// Pixel centre (x + 0.5, y + 0.5) against the screen triangle a, b, c in
// double: `inside` strictly, with its barycentric weights `l`; `clear` is
// false within 1e-4 pixel (times the length of a-b) of an edge line, where
// float rounding and the fill rule may decide either way.
struct CentreTest {
    bool clear = false, inside = false;
    double l[3] = {0, 0, 0};
};
inline double edge_function(glm::dvec2 a, glm::dvec2 b, glm::dvec2 p) {
    return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}
inline CentreTest centre_test(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, int x, int y) {
    const glm::dvec2 p(x + 0.5, y + 0.5);
    const double area = edge_function(a, b, c);
    double w0 = edge_function(b, c, p), w1 = edge_function(c, a, p), w2 = edge_function(a, b, p);
    if (area < 0) w0 = -w0, w1 = -w1, w2 = -w2;
    const double margin = 1e-4 * std::max(1.0, std::sqrt(glm::dot(b - a, b - a)));
    CentreTest t;
    t.clear = !(std::abs(w0) < margin || std::abs(w1) < margin || std::abs(w2) < margin);
    t.inside = area != 0 && w0 > 0 && w1 > 0 && w2 > 0;
    if (t.inside) t.l[0] = w0 / std::abs(area), t.l[1] = w1 / std::abs(area), t.l[2] = w2 / std::abs(area);
    return t;
}

// A camera at the origin looking along +z with R = I: world = camera space,
// so a point (X, Y, Z) lands on screen at (f X / Z + W/2, f Y / Z + H/2).
inline Camera identity_camera(float focal) {
    Camera c;
    c.position = glm::vec3(0.0f);
    c.rotation = glm::mat3(1.0f);
    c.focal = focal;
    return c;
}

// A triangle of constant colour with its lab face normal.
inline Triangle flat_triangle(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 rho) {
    Triangle t;
    t.pos = {a, b, c};
    glm::vec3 n = glm::normalize(glm::cross(c - a, b - a));
    t.normal = {n, n, n};
    t.rho = {rho, rho, rho};
    return t;
}

// The scene's triangles in submission order, assembled from its meshes.
inline std::vector<Triangle> triangles_of(const Scene& scene) {
    std::vector<Triangle> out;
    out.reserve(scene.triangle_count());
    scene.for_each_triangle(0, scene.triangle_count(), [&](const Triangle& t) { out.push_back(t); });
    return out;
}

// Triangle i of the scene (throws std::out_of_range past the last).
inline Triangle triangle_at(const Scene& scene, size_t i) {
    if (i >= scene.triangle_count()) throw std::out_of_range("no triangle " + std::to_string(i));
    Triangle out;
    scene.for_each_triangle(i, i + 1, [&](const Triangle& t) { out = t; });
    return out;
}

// Replaces the scene's geometry by these triangles (Scene::add, in order).
inline void set_triangles(Scene& scene, const std::vector<Triangle>& triangles) {
    scene.clear_geometry();
    for (const Triangle& t : triangles) scene.add(t);
}

// Calls f(Triangle&) on every triangle, then stores them back as a soup.
template <class F>
void edit_triangles(Scene& scene, F f) {
    std::vector<Triangle> triangles = triangles_of(scene);
    for (Triangle& t : triangles) f(t);
    set_triangles(scene, triangles);
}

// Appends from's meshes to `to` (after its own: later in submission order).
inline void append_meshes(Scene& to, const Scene& from) {
    for (const Mesh& mesh : from.meshes()) to.add_mesh(mesh);
}

// A scene of these triangles (Scene::add, in order).
inline Scene scene_of(const std::vector<Triangle>& triangles) {
    Scene scene;
    set_triangles(scene, triangles);
    return scene;
}

// The world point that projects to screen (x, y) at depth z through identity_camera(f).
inline glm::vec3 unproject(float x, float y, float z, float f, int w, int h) {
    return {(x - 0.5f * w) * z / f, (y - 0.5f * h) * z / f, z};
}

inline RenderSettings settings_for(Camera cam, Mode mode) {
    RenderSettings s;
    s.camera = cam;
    s.mode = mode;
    return s;
}

// A random view of the scenes the randomised tests build around the origin:
// the camera near SPEC's default, turned and rolled, a random focal length,
// light and (a quarter of the time) a near plane that cuts the scene.
inline RenderSettings random_view(std::mt19937_64& rng, int h) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    RenderSettings set;
    set.camera.position = glm::vec3(u(rng) * 0.5f, u(rng) * 0.5f, -3.0f + u(rng) * 1.5f);
    set.camera.rotation = rotation_from_angles(u(rng) * 0.6f, u(rng) * 0.6f, u(rng) * 3.14f);
    set.camera.focal = h * (1.0f + 0.5f * u(rng));
    set.light.position = glm::vec3(u(rng), u(rng), -1.0f + u(rng));
    set.near = rng() % 4 == 0 ? 0.3f : 1e-3f;
    return set;
}

}  // namespace raster::test
