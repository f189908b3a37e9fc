#include "core/reference.h"

namespace raster {

FrameStats ReferenceRenderer::render(const Scene& scene, const RenderSettings& settings,
                                     Framebuffer& fb) {
    fb.clear();
    const FrameSetup fs = make_frame_setup(settings, fb.width, fb.height);
    const ShadeContext ctx{settings.light, &scene.textures, settings.encoding};
    const Rect image{0, 0, fb.width, fb.height};
    if (rows_.size() < static_cast<size_t>(fb.height)) rows_.resize(fb.height);
    FrameStats stats;
    stats.triangles = scene.triangle_count();
    PixelCounts counts;
    scene.for_each_triangle(0, scene.triangle_count(), [&](const Triangle& tri) {
        switch (settings.mode) {
            case Mode::Points: {
                ScreenPoint points[3];
                int n = setup_points(tri, fs, stats.setup, points);
                for (int i = 0; i < n; ++i) draw_point(points[i], fb, counts);
                break;
            }
            case Mode::Wireframe: {
                ScreenLine lines[kMaxClippedLines];
                int n = setup_lines(tri, fs, stats.setup, lines);
                for (int i = 0; i < n; ++i) draw_line(lines[i], image, fb, counts);
                break;
            }
            default: {
                ScreenTriangle tris[kMaxClippedTriangles];
                int n = setup_triangle(tri, fs, stats.setup, tris);
                for (int i = 0; i < n; ++i) draw_triangle(tris[i], image, ctx, rows_.data(), fb, counts);
            }
        }
    });
    stats.pixels_shaded = counts.shaded;
    stats.pixels_written = counts.written;
    return stats;
}

}  // namespace raster
