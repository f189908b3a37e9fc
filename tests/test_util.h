// Small helpers shared by the tests: scenes built in code and renders.
#pragma once

#include <string>
#include <vector>

#include "core/reference.h"
#include "core/scene.h"

namespace raster::test {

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

}  // namespace raster::test
