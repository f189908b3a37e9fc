// The llvmpipe peer (bench/peer_gl.h, issue 12 §1): the image comparison on
// images built by hand, our Cornell render against llvmpipe's within a stated
// bound, and the message when Mesa is missing.
#include <cmath>
#include <cstdlib>

#include <gtest/gtest.h>

#include "bench/peer_gl.h"
#include "core/reference.h"
#include "scenes/builtin.h"
#include "scenes/registry.h"

namespace raster {
namespace {

Framebuffer filled(int w, int h, uint32_t color) {
    Framebuffer fb(w, h);
    std::fill(fb.color.begin(), fb.color.end(), color);
    return fb;
}

TEST(PeerCompare, IdenticalImagesAgreeFully) {
    Framebuffer a = filled(10, 10, 0xff204080u);
    peer::ImageAgreement r = peer::compare_images(a, a);
    EXPECT_EQ(r.frac_gt16, 0.0);
    EXPECT_EQ(r.psnr_db, peer::kPsnrCapDb);
}

TEST(PeerCompare, CountsPixelsBeyondSixteenInAnyChannel) {
    Framebuffer a = filled(10, 10, 0xff000000u), b = a;
    b.color[3] = 0xff000000u | 17;           // red 17 apart: counts
    b.color[4] = 0xff000000u | (17u << 16);  // blue 17 apart: counts
    b.color[5] = 0xff000000u | (16u << 8);   // green 16 apart: does not
    peer::ImageAgreement r = peer::compare_images(a, b);
    EXPECT_DOUBLE_EQ(r.frac_gt16, 2.0 / 100.0);
    // MSE over 300 channel values: (17^2 + 17^2 + 16^2) / 300.
    const double mse = (17.0 * 17 + 17.0 * 17 + 16.0 * 16) / 300.0;
    EXPECT_NEAR(r.psnr_db, 10.0 * std::log10(255.0 * 255.0 / mse), 1e-9);
}

TEST(PeerCompare, DifferentSizesDisagreeFully) {
    peer::ImageAgreement r = peer::compare_images(filled(4, 4, 0), filled(4, 5, 0));
    EXPECT_EQ(r.frac_gt16, 1.0);
}

TEST(PeerThreads, OneThreadIsLlvmpipeSingleThreaded) {
    EXPECT_EQ(peer::lp_threads_for(1), 0);
    EXPECT_EQ(peer::lp_threads_for(2), 2);
    EXPECT_EQ(peer::lp_threads_for(8), 8);
}

TEST(PeerMissing, SimulatedAbsenceNamesThePackage) {
    setenv("RASTER_PEER_SIMULATE_MISSING", "libegl-mesa0", 1);
    const std::string why = peer::unavailable_reason();
    std::string error;
    auto p = peer::LlvmpipePeer::create(0, error);
    unsetenv("RASTER_PEER_SIMULATE_MISSING");
    EXPECT_NE(why.find("libegl-mesa0"), std::string::npos) << why;
    EXPECT_EQ(p, nullptr);
    EXPECT_NE(error.find("libegl-mesa0"), std::string::npos) << error;
}

// Pixels on which two SPEC-conforming renderers may differ by more than
// 16/255: those whose centre lies within llvmpipe's vertex snapping (1/256
// pixel) or rounding of an edge, i.e. a thin band along the edges. Cornell at
// 320x240 has ~3000 px of edges; even a 1-pixel band on every edge is ~1.5 %
// of 76800 pixels, and only ties inside it can flip, so 0.5 % is a bound a
// correct peer meets by a wide margin while a wrong camera, depth test or
// lighting formula misses it by far (they change whole faces).
constexpr double kMaxFracGt16 = 0.005;

// Renders `scene` both ways at w x h and checks colour and depth agreement.
void expect_agreement(const Scene& scene, Mode mode, int w, int h) {
    RenderSettings s;
    s.mode = mode;
    s.camera.focal = static_cast<float>(h);
    if (scene.view) {
        s.camera.position = scene.view->position;
        s.camera.rotation = scene.view->rotation;
        s.camera.focal = scene.view->focal_over_height * h;
    }
    Framebuffer ours(w, h), theirs;
    ReferenceRenderer().render(scene, s, ours);
    std::string error;
    auto p = peer::LlvmpipePeer::create(0, error);
    ASSERT_TRUE(p) << error;
    ASSERT_TRUE(p->prepare(scene, s, w, h, error)) << error;
    p->render();
    p->read(theirs);
    peer::ImageAgreement a = peer::compare_images(ours, theirs);
    EXPECT_LT(a.frac_gt16, kMaxFracGt16) << "PSNR " << a.psnr_db << " dB";
    // Depth: where both drew, the same zinv to float rounding of a depth buffer.
    int both = 0, far = 0;
    for (size_t i = 0; i < ours.depth.size(); ++i) {
        if (ours.depth[i] <= 0 || theirs.depth[i] <= 0) continue;
        ++both;
        far += std::abs(theirs.depth[i] - ours.depth[i]) > 1e-3f * ours.depth[i];
    }
    EXPECT_GT(both, w * h / 10);
    EXPECT_LT(far, both / 200);
}

class PeerCornell : public ::testing::TestWithParam<Mode> {};

TEST_P(PeerCornell, MatchesOurRender) {
    if (std::string why = peer::unavailable_reason(); !why.empty()) GTEST_SKIP() << why;
    expect_agreement(cornell_box(), GetParam(), 320, 240);
}

// Smooth normals (renormalised per pixel) and many small triangles.
TEST(PeerSphereGrid, MatchesOurRender) {
    if (std::string why = peer::unavailable_reason(); !why.empty()) GTEST_SKIP() << why;
    expect_agreement(sphere_grid(4), Mode::Pixel, 320, 240);
}

// A textured glTF model (base-colour texture, bilinear, repeat): the peer's
// texture upload and sampling against core/'s.
TEST(PeerTextured, DuckMatchesOurRender) {
    if (std::string why = peer::unavailable_reason(); !why.empty()) GTEST_SKIP() << why;
    const std::string duck = std::string(RASTER_SHARED_DIR) + "/gltf-samples/Duck/glTF/Duck.gltf";
    if (FILE* f = std::fopen(duck.c_str(), "rb")) std::fclose(f);
    else GTEST_SKIP() << "no glTF sample at " << duck << " (RASTER_SHARED_DIR)";
    Scene scene = load_scene(duck);
    ASSERT_FALSE(scene.textures.empty());
    expect_agreement(scene, Mode::Pixel, 320, 240);
}

INSTANTIATE_TEST_SUITE_P(Modes, PeerCornell, ::testing::Values(Mode::Flat, Mode::Vertex, Mode::Pixel),
                         [](const auto& info) { return std::string(mode_name(info.param)); });

}  // namespace
}  // namespace raster
