// The shared glTF sample models: triangle counts from an independent reading
// of their JSON, non-empty renders under automatic framing in every mode, and
// the reference and tiled paths byte-identical on them.
#include <fstream>
#include <functional>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/reference.h"
#include "scenes/gltf.h"
#include "tiler/tiled_renderer.h"

namespace raster {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kSamples = fs::path(RASTER_SHARED_DIR) / "gltf-samples";

// Every sample's glTF/ variant (.gltf), by model name.
std::vector<std::pair<std::string, fs::path>> sample_files() {
    std::vector<std::pair<std::string, fs::path>> out;
    for (const auto& model : fs::directory_iterator(kSamples)) {
        fs::path dir = model.path() / "glTF";
        if (!fs::is_directory(dir)) continue;
        for (const auto& file : fs::directory_iterator(dir))
            if (file.path().extension() == ".gltf") out.emplace_back(model.path().filename().string(), file.path());
    }
    std::sort(out.begin(), out.end());
    return out;
}

#define SKIP_WITHOUT_SAMPLES()                                                                       \
    if (!fs::is_directory(kSamples))                                                                 \
        GTEST_SKIP() << "no glTF samples at " << kSamples << " (the ../shared folder is absent)";

// Triangles the file describes, read straight from its JSON: per primitive,
// the index count (or POSITION's count) turned into triangles by its mode.
size_t triangles_in_json(const json& gltf) {
    const json& accessors = gltf["accessors"];
    auto primitive_triangles = [&](const json& p) -> size_t {
        int mode = p.value("mode", 4);
        size_t n = p.contains("indices") ? accessors[p["indices"].get<int>()]["count"].get<size_t>()
                                         : accessors[p["attributes"]["POSITION"].get<int>()]["count"].get<size_t>();
        if (mode == 4) return n / 3;
        if (mode == 5 || mode == 6) return n >= 3 ? n - 2 : 0;
        return 0;
    };
    size_t total = 0;
    std::function<void(int)> visit = [&](int node_index) {
        const json& node = gltf["nodes"][node_index];
        if (node.contains("mesh"))
            for (const json& p : gltf["meshes"][node["mesh"].get<int>()]["primitives"]) total += primitive_triangles(p);
        for (const json& child : node.value("children", json::array())) visit(child.get<int>());
    };
    int scene = gltf.value("scene", 0);
    for (const json& root : gltf["scenes"][scene]["nodes"]) visit(root.get<int>());
    return total;
}

TEST(GltfSamples, TriangleCountsMatchTheJson) {
    SKIP_WITHOUT_SAMPLES();
    auto files = sample_files();
    ASSERT_FALSE(files.empty());
    for (const auto& [name, path] : files) {
        SCOPED_TRACE(name);
        json gltf = json::parse(std::ifstream(path));
        GltfLoad loaded = read_gltf_file(path.string(), {});
        EXPECT_EQ(loaded.scene.triangle_count(), triangles_in_json(gltf));
        EXPECT_GT(loaded.scene.triangle_count(), 0u);
    }
}

size_t drawn_pixels(const Framebuffer& fb) {
    return static_cast<size_t>(std::count_if(fb.depth.begin(), fb.depth.end(), [](float z) { return z > 0.0f; }));
}

TEST(GltfSamples, RenderNonEmptyInEveryModeOnBothPathsAlike) {
    SKIP_WITHOUT_SAMPLES();
    TiledOptions options;
    options.threads = 2;
    options.tile = 16;
    TiledRenderer tiled(options);
    ReferenceRenderer reference;
    const int W = 80, H = 64;
    for (const auto& [name, path] : sample_files()) {
        SCOPED_TRACE(name);
        GltfLoad loaded = read_gltf_file(path.string(), {});
        const Scene& scene = loaded.scene;
        ASSERT_TRUE(scene.view && scene.light);
        for (Mode mode : kAllModes) {
            SCOPED_TRACE(mode_name(mode));
            RenderSettings s;
            s.mode = mode;
            s.camera.position = scene.view->position;
            s.camera.rotation = scene.view->rotation;
            s.camera.focal = scene.view->focal_over_height * H;
            s.light = *scene.light;
            Framebuffer a(W, H), b(W, H);
            reference.render(scene, s, a);
            tiled.render(scene, s, b);
            EXPECT_GT(drawn_pixels(a), 0u);
            EXPECT_EQ(a.color, b.color);
            EXPECT_EQ(a.depth, b.depth);
        }
    }
}

TEST(GltfSamples, SparseSampleMatchesItsAccessorBounds) {
    SKIP_WITHOUT_SAMPLES();
    fs::path path = kSamples / "SimpleSparseAccessor" / "glTF" / "SimpleSparseAccessor.gltf";
    json gltf = json::parse(std::ifstream(path));
    // The accessor's min / max describe the densified data (glTF requires it);
    // the file has one node without a transform.
    const json& accessor = gltf["accessors"][gltf["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<int>()];
    ASSERT_TRUE(accessor.contains("sparse"));
    SceneBounds bounds = scene_bounds(read_gltf_file(path.string(), {}).scene);
    std::vector<double> lo = accessor["min"], hi = accessor["max"];
    // Renderer (x, -y, -z): y and z swap their min and max.
    EXPECT_FLOAT_EQ(bounds.min.x, lo[0]);
    EXPECT_FLOAT_EQ(bounds.max.x, hi[0]);
    EXPECT_FLOAT_EQ(bounds.min.y, -hi[1]);
    EXPECT_FLOAT_EQ(bounds.max.y, -lo[1]);
}

TEST(GltfSamples, CamerasSample) {
    SKIP_WITHOUT_SAMPLES();
    fs::path path = kSamples / "Cameras" / "glTF" / "Cameras.gltf";
    SceneOptions options;
    options.camera = 0;
    GltfLoad loaded = read_gltf_file(path.string(), options);
    EXPECT_EQ(loaded.camera_nodes, 2);
    ASSERT_TRUE(loaded.scene.view);
    // Node 1: translation (0.5, 0.5, 3), yfov 0.7.
    EXPECT_EQ(loaded.scene.view->position, glm::vec3(0.5f, -0.5f, -3.0f));
    EXPECT_FLOAT_EQ(loaded.scene.view->focal_over_height, static_cast<float>(1.0 / (2.0 * std::tan(0.35))));
    options.camera = 1;
    EXPECT_THROW(read_gltf_file(path.string(), options), SceneError);  // orthographic
}

}  // namespace
}  // namespace raster
