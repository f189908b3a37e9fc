// Camera and projection against SPEC.md's formulas, evaluated independently
// in double precision.
#include <cmath>

#include <gtest/gtest.h>

#include "core/framebuffer.h"
#include "core/reference.h"
#include "scenes/builtin.h"
#include "test_util.h"

namespace raster {
namespace {

using M = std::array<std::array<double, 3>, 3>;

M mul(const M& a, const M& b) {
    M r{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
    return r;
}

TEST(Camera, RotationIsRzRxRyRowByRow) {
    const double yaw = 0.3, pitch = -0.7, roll = 1.1;
    M ry{{{std::cos(yaw), 0, std::sin(yaw)}, {0, 1, 0}, {-std::sin(yaw), 0, std::cos(yaw)}}};
    M rx{{{1, 0, 0}, {0, std::cos(pitch), -std::sin(pitch)}, {0, std::sin(pitch), std::cos(pitch)}}};
    M rz{{{std::cos(roll), -std::sin(roll), 0}, {std::sin(roll), std::cos(roll), 0}, {0, 0, 1}}};
    M expected = mul(rz, mul(rx, ry));
    glm::mat3 r = rotation_from_angles(yaw, pitch, roll);
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col)
            EXPECT_NEAR(r[col][row], expected[row][col], 1e-6) << row << "," << col;
    Camera cam;
    cam.rotation = r;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(cam.forward()[i], expected[2][i], 1e-6);
}

TEST(Camera, YawTurnsTowardsPlusX) {
    // With yaw > 0 the view direction (third row of R) is (-sin, 0, cos).
    Camera cam;
    cam.rotation = rotation_from_angles(0.5f, 0, 0);
    EXPECT_NEAR(cam.forward().x, -std::sin(0.5), 1e-6);
    EXPECT_NEAR(cam.forward().z, std::cos(0.5), 1e-6);
}

// Points mode lights the pixel holding each projected vertex: the room's 8
// corners in the default view land where SPEC's projection says.
TEST(Projection, CornellCornersInDefaultView) {
    const int w = 500, h = 500;
    Scene box = cornell_box();
    Framebuffer fb(w, h);
    RenderSettings s;
    s.camera.focal = h;
    s.mode = Mode::Points;
    ReferenceRenderer().render(box, s, fb);
    int checked = 0;
    for (int cx : {-1, 1})
        for (int cy : {-1, 1})
            for (int cz : {-1, 1}) {
                double z = cz + 3.001;
                double x = h * cx / z + w / 2.0, y = h * cy / z + h / 2.0;
                int px = static_cast<int>(std::floor(x)), py = static_cast<int>(std::floor(y));
                ASSERT_TRUE(px >= 0 && px < w && py >= 0 && py < h);
                size_t i = static_cast<size_t>(py) * w + px;
                EXPECT_NEAR(fb.depth[i], 1.0 / z, 1e-5) << cx << cy << cz;
                ++checked;
            }
    EXPECT_EQ(checked, 8);
}

// Arbitrary cameras: each vertex of a random point cloud lands on its
// projected pixel with depth 1 / q.z.
TEST(Projection, RandomCamerasMatchFormula) {
    const int w = 97, h = 61;
    for (int trial = 0; trial < 50; ++trial) {
        Camera cam;
        cam.position = glm::vec3(0.1f * trial - 2.0f, 0.05f * trial, -4.0f);
        cam.rotation = rotation_from_angles(0.03f * trial, -0.02f * trial, 0.05f * trial);
        cam.focal = 40.0f + trial;
        glm::vec3 p(0.3f, -0.2f, 0.5f);
        glm::vec3 q = cam.rotation * (p - cam.position);
        // Independent projection in double.
        double qx = 0, qy = 0, qz = 0;
        const glm::mat3& r = rotation_from_angles(0.03f * trial, -0.02f * trial, 0.05f * trial);
        glm::dvec3 d = glm::dvec3(p) - glm::dvec3(cam.position);
        for (int k = 0; k < 3; ++k) {
            qx += r[k][0] * d[k];
            qy += r[k][1] * d[k];
            qz += r[k][2] * d[k];
        }
        EXPECT_NEAR(q.z, qz, 1e-4);
        if (qz < 0.1) continue;
        double x = cam.focal * qx / qz + w / 2.0, y = cam.focal * qy / qz + h / 2.0;
        if (x < 1 || x > w - 1 || y < 1 || y > h - 1) continue;
        // Skip points within a hair of a pixel boundary (rounding may move them).
        if (std::abs(x - std::round(x)) < 1e-3 || std::abs(y - std::round(y)) < 1e-3) continue;
        Scene s;
        s.add(test::flat_triangle(p, p + glm::vec3(0, 0, 50), p + glm::vec3(0, 0, 60), glm::vec3(1)));
        Framebuffer fb(w, h);
        ReferenceRenderer().render(s, test::settings_for(cam, Mode::Points), fb);
        size_t i = static_cast<size_t>(std::floor(y)) * w + static_cast<size_t>(std::floor(x));
        EXPECT_NEAR(fb.depth[i], 1.0 / qz, 1e-5) << "trial " << trial;
    }
}

}  // namespace
}  // namespace raster
