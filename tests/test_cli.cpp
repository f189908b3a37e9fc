// `raster render` as users and other tools call it: outputs on success, and
// one line on stderr with exit code 2 for every class of bad input.
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

struct Outcome {
    int exit_code = -1;  // -1: killed by a signal
    std::string out, err;
};

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

fs::path scratch() {
    static fs::path dir = [] {
        fs::path d = fs::temp_directory_path() / ("raster-cli-test-" + std::to_string(::getpid()));
        fs::create_directories(d);
        return d;
    }();
    return dir;
}

// `prefix` runs in the same sh before raster (e.g. "ulimit -f 4; exec").
Outcome raster_in_shell(const std::string& prefix, const std::string& args) {
    fs::path out = scratch() / "stdout", err = scratch() / "stderr";
    std::ostringstream cmd;  // (not operator+ chains: GCC 12's -Wrestrict false positive)
    cmd << prefix << " '" << RASTER_BIN << "' " << args << " >'" << out.string() << "' 2>'" << err.string() << "' </dev/null";
    int status = std::system(cmd.str().c_str());
    Outcome r;
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}
Outcome raster(const std::string& args) { return raster_in_shell("", args); }

std::string png(const std::string& name) {
    std::string quoted = "'";  // appended, not operator+: GCC 12's -Wrestrict false positive
    quoted.append((scratch() / name).string()).append("'");
    return quoted;
}

// PNG signature, then IHDR's big-endian width and height.
std::pair<int, int> png_size(const fs::path& p) {
    std::string s = slurp(p);
    if (s.size() < 24 || s.compare(1, 3, "PNG") != 0) return {0, 0};
    auto be = [&](size_t i) {
        return (uint8_t(s[i]) << 24) | (uint8_t(s[i + 1]) << 16) | (uint8_t(s[i + 2]) << 8) | uint8_t(s[i + 3]);
    };
    return {static_cast<int>(be(16)), static_cast<int>(be(20))};
}

TEST(Cli, RendersEveryModeToPngOfTheRequestedSize) {
    for (const char* mode : {"points", "wireframe", "flat", "vertex", "pixel"}) {
        for (const char* path : {"reference", "tiled"}) {
            std::string name = std::string(mode) + "-" + path + ".png";
            Outcome r = raster(std::string("render --mode ") + mode + " --path " + path + " --size 120x90 --out " + png(name));
            ASSERT_EQ(r.exit_code, 0) << r.err;
            EXPECT_EQ(png_size(scratch() / name), std::make_pair(120, 90));
        }
        EXPECT_EQ(slurp(scratch() / (std::string(mode) + "-reference.png")),
                  slurp(scratch() / (std::string(mode) + "-tiled.png")));
    }
}

TEST(Cli, DepthOutIsFloat32PerPixel) {
    Outcome r = raster("render --size 31x17 --out " + png("d.png") + " --depth-out '" + (scratch() / "d.raw").string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::string raw = slurp(scratch() / "d.raw");
    ASSERT_EQ(raw.size(), 31u * 17u * 4u);
    // Pixel (15, 6) sees the back wall (z = 1) above the tall block: zinv = 1 / 4.001.
    float z;
    std::memcpy(&z, raw.data() + (6 * 31 + 15) * 4, 4);
    EXPECT_NEAR(z, 1.0 / 4.001, 1e-4);
}

TEST(Cli, FramesPrintsOneJsonLine) {
    Outcome r = raster("render --frames 3 --threads 2 --size 64x48 --out " + png("f.png"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["frames"], 3);
    EXPECT_EQ(j["triangles"], 30);
    EXPECT_EQ(j["width"], 64);
    EXPECT_EQ(j["height"], 48);
    EXPECT_EQ(j["path"], "tiled");
    EXPECT_EQ(j["threads"], 2);
    EXPECT_LE(j["ms_min"].get<double>(), j["ms_median"].get<double>());
}

TEST(Cli, ViewFlagsChangeThePicture) {
    ASSERT_EQ(raster("render --size 64x48 --out " + png("v0.png")).exit_code, 0);
    for (const char* flags : {"--cam 0.1,0,-3", "--yaw 0.2", "--pitch 0.1", "--roll 0.3", "--focal 30",
                              "--light 0,0,-2", "--light-power 3", "--indirect 0.1,0.2,0.3", "--near 2.5",
                              "--scene sphere-grid:2"}) {
        Outcome r = raster(std::string("render --size 64x48 ") + flags + " --out " + png("v1.png"));
        ASSERT_EQ(r.exit_code, 0) << flags << ": " << r.err;
        EXPECT_NE(slurp(scratch() / "v0.png"), slurp(scratch() / "v1.png")) << flags;
    }
}

// A built-in scene exported as glTF under a root node scaled by `s`.
fs::path scaled_export(const std::string& spec, double s, const std::string& name) {
    fs::path plain = scratch() / (name + "-plain.gltf"), out = scratch() / (name + ".gltf");
    Outcome r = raster("export --scene " + spec + " --out '" + plain.string() + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    nlohmann::json j = nlohmann::json::parse(slurp(plain));
    nlohmann::json& scene = j["scenes"][j.value("scene", 0)];
    j["nodes"].push_back({{"children", scene["nodes"]}, {"scale", {s, s, s}}});
    scene["nodes"] = {j["nodes"].size() - 1};
    std::ofstream(out) << j.dump();
    return out;
}

// The flags `raster info` prints for the automatic view.
std::string info_flags(const fs::path& scene) {
    Outcome r = raster("info '" + scene.string() + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::string marker = "automatic view: raster render ";
    size_t at = r.out.find(marker);
    if (at == std::string::npos) {
        ADD_FAILURE() << "no automatic view in: " << r.out;
        return {};
    }
    std::string flags = r.out.substr(at + marker.size());
    return flags.substr(0, flags.find('\n'));
}

// --untextured on render, export and info: the textured plane exported with
// and without its texture; the textured file drawn --untextured is the
// untextured export's picture, and differs from the textured one.
TEST(Cli, UntexturedIsTheSceneWithItsTexturesRemoved) {
    const fs::path with = scratch() / "plane.gltf", without = scratch() / "plane-untextured.gltf";
    ASSERT_EQ(raster("export --scene textured-plane --out '" + with.string() + "'").exit_code, 0);
    ASSERT_EQ(raster("export --scene textured-plane --untextured --out '" + without.string() + "'").exit_code, 0);
    const nlohmann::json j = nlohmann::json::parse(slurp(without));
    EXPECT_FALSE(j.contains("textures") || j.contains("images")) << j.dump();
    const std::string view = " --camera 0 --size 64x48 --out ";
    ASSERT_EQ(raster("render --scene '" + with.string() + "' --untextured" + view + png("u0.png")).exit_code, 0);
    ASSERT_EQ(raster("render --scene '" + without.string() + "'" + view + png("u1.png")).exit_code, 0);
    ASSERT_EQ(raster("render --scene '" + with.string() + "'" + view + png("u2.png")).exit_code, 0);
    EXPECT_EQ(slurp(scratch() / "u0.png"), slurp(scratch() / "u1.png"));
    EXPECT_NE(slurp(scratch() / "u0.png"), slurp(scratch() / "u2.png"));
    EXPECT_NE(raster("info textured-plane --untextured").out.find("textures: 0"), std::string::npos);
    EXPECT_NE(raster("info textured-plane").out.find("textures: 1"), std::string::npos);
}

TEST(Cli, InfoFlagsAreAcceptedByRenderAtEverySceneSize) {
    const std::pair<const char*, double> cases[] = {
        {"cornell", 1.0}, {"cornell", 1e-6}, {"cornell", 6e-10}, {"sphere-grid:2", 1e-3},
        {"cornell", 1e12}, {"sphere-grid:2", 5e16}, {"cornell", 5.7e16}};
    int n = 0;
    for (const auto& [spec, s] : cases) {
        std::string name = "scaled" + std::to_string(n++);
        fs::path scene = scaled_export(spec, s, name);
        std::string flags = info_flags(scene);
        SCOPED_TRACE(flags);
        // The flags are the scene's own and a file name with no spaces: pass them as they are.
        Outcome with_flags = raster("render " + flags + " --size 64x48 --out " + png(name + "-flags.png"));
        ASSERT_EQ(with_flags.exit_code, 0) << with_flags.err;
        Outcome automatic = raster("render --scene '" + scene.string() + "' --size 64x48 --out " + png(name + ".png"));
        ASSERT_EQ(automatic.exit_code, 0) << automatic.err;
        EXPECT_EQ(slurp(scratch() / (name + ".png")), slurp(scratch() / (name + "-flags.png")));
        EXPECT_TRUE(with_flags.err.empty()) << with_flags.err;
    }
}

TEST(Cli, ScenesOutsideTheSizeRangeExitTwoNamingTheirRadius) {
    for (double s : {1e-10, 1e18}) {
        fs::path scene = scaled_export("cornell", s, "out-of-range");
        for (const std::string& cmd : {"info '" + scene.string() + "'",
                                       "render --scene '" + scene.string() + "' --out " + png("oor.png")}) {
            Outcome r = raster(cmd);
            EXPECT_EQ(r.exit_code, 2) << cmd;
            EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
            EXPECT_NE(r.err.find("radius 1.73"), std::string::npos) << r.err;
            EXPECT_NE(r.err.find("[1e-09, 1e+17]"), std::string::npos) << r.err;
        }
    }
}

TEST(Cli, OutMustBeNamedPngAnyCase) {
    for (const char* name : {"x.jpg", "x.JPEG", "x.png.txt", "x", "x.pngx"}) {
        Outcome r = raster(std::string("render --size 8x8 --out ") + png(name));
        EXPECT_EQ(r.exit_code, 2) << name;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_NE(r.err.find(".png"), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(scratch() / name)) << name;
    }
    Outcome r = raster("render --size 8x8 --out " + png("upper.PNG"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(png_size(scratch() / "upper.PNG"), std::make_pair(8, 8));
}

// Runs raster under a file-size limit of `blocks` (sh's ulimit -f), with
// SIGXFSZ ignored so that an oversized write fails with EFBIG instead.
Outcome raster_with_file_limit(int blocks, const std::string& args) {
    return raster_in_shell("trap '' XFSZ; ulimit -f " + std::to_string(blocks) + "; exec", args);
}

// Files in `dir` other than `keep`: leftovers of a failed write.
std::vector<std::string> stray_files(const fs::path& dir, const std::string& keep = "") {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename() != keep) out.push_back(e.path().filename().string());
    return out;
}

TEST(Cli, OutputsFollowLinksAndWriteFifosInPlace) {
    fs::path dir = scratch() / "special";
    fs::create_directories(dir);
    // A symbolic link: the file it names gets the picture, the link stays.
    std::ofstream(dir / "real.png") << "old";
    fs::create_symlink("real.png", dir / "link.png");
    ASSERT_EQ(raster("render --size 20x10 --out '" + (dir / "link.png").string() + "'").exit_code, 0);
    EXPECT_TRUE(fs::is_symlink(dir / "link.png"));
    EXPECT_EQ(png_size(dir / "real.png"), std::make_pair(20, 10));
    // A FIFO (as /dev/stdout or /dev/null would be) is written, not renamed onto.
    ASSERT_EQ(::mkfifo((dir / "depth.fifo").c_str(), 0600), 0);
    // The reading end is opened here first (non-blocking), so the reader is
    // there before the renderer starts however loaded the machine is; 800
    // bytes fit in the pipe's buffer, so the renderer never waits for a read.
    const int reader = ::open((dir / "depth.fifo").c_str(), O_RDONLY | O_NONBLOCK);
    ASSERT_GE(reader, 0);
    Outcome r = raster("render --size 20x10 --out " + png("fifo.png") + " --depth-out '" + (dir / "depth.fifo").string() + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::is_fifo(dir / "depth.fifo"));
    char buffer[2 * 20 * 10 * 4];
    const ssize_t got = ::read(reader, buffer, sizeof buffer);
    ::close(reader);
    EXPECT_EQ(got, static_cast<ssize_t>(20u * 10u * 4u));
    // Nobody reading: an error at once, not a hang.
    r = raster("render --size 20x10 --out " + png("fifo.png") + " --depth-out '" + (dir / "depth.fifo").string() + "'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("a FIFO that nobody reads"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_fifo(dir / "depth.fifo"));
}

TEST(Cli, LongestOutputNamesGetATemporary) {
    const std::string name = std::string(251, 'n') + ".png";  // NAME_MAX is 255
    Outcome r = raster("render --size 8x8 --out " + png(name));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(png_size(scratch() / name), std::make_pair(8, 8));
}

TEST(Cli, FailedWritesLeaveNoOutputBehind) {
    fs::path dir = scratch() / "limited";
    fs::create_directories(dir);
    const std::string outs = " --size 300x300 --out '" + (dir / "big.png").string() + "' --depth-out '" +
                             (dir / "big.raw").string() + "'";
    // The PNG (~15 kB) over the limit; then the PNG under it but the depth
    // (360 kB) over: neither output may appear, nor a temporary stay.
    for (int blocks : {4, 120}) {
        SCOPED_TRACE(blocks);
        Outcome r = raster_with_file_limit(blocks, "render" + outs);
        EXPECT_EQ(r.exit_code, 2) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_NE(r.err.find("cannot write"), std::string::npos) << r.err;
        EXPECT_EQ(stray_files(dir), std::vector<std::string>{});
    }
    // An existing output survives a failed render untouched.
    std::ofstream(dir / "big.png") << "old";
    EXPECT_EQ(raster_with_file_limit(4, "render" + outs).exit_code, 2);
    EXPECT_EQ(slurp(dir / "big.png"), "old");
    EXPECT_EQ(stray_files(dir, "big.png"), std::vector<std::string>{});
    // And is replaced whole by a render that succeeds.
    ASSERT_EQ(raster("render" + outs).exit_code, 0);
    EXPECT_EQ(png_size(dir / "big.png"), std::make_pair(300, 300));
    EXPECT_EQ(fs::file_size(dir / "big.raw"), 300u * 300u * 4u);
    // Export too.
    Outcome e = raster_with_file_limit(1, "export --out '" + (dir / "box.glb").string() + "'");
    EXPECT_EQ(e.exit_code, 2) << e.err;
    EXPECT_NE(e.err.find("box.glb"), std::string::npos) << e.err;
    EXPECT_FALSE(fs::exists(dir / "box.glb"));
    EXPECT_EQ(stray_files(dir, "big.png").size(), 1u);  // big.raw
}

// A picture with nothing drawn says why on stderr (one warning line) and
// still exits 0 with the (black) image written: the view is valid, only empty.
TEST(Cli, NothingDrawnWarns) {
    fs::path empty = scratch() / "empty.gltf";
    std::ofstream(empty) << R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": []}]})";
    const std::pair<std::string, std::string> cases[] = {
        {"--scene '" + empty.string() + "'", "no triangles"},
        {"--yaw 3.14159", "no triangle lands on a pixel"},                 // looking away from the box
        {"--mode points --yaw 3.14159", "no triangle lands on a pixel"},
        {"--cam 3e38,0,3e38 --yaw 0.785", "non-finite"},                   // R (p - c) overflows
    };
    for (const auto& [flags, why] : cases) {
        for (const char* path : {"reference", "tiled"}) {
            Outcome r = raster("render --size 32x24 --path " + std::string(path) + " " + flags + " --out " + png("black.png"));
            EXPECT_EQ(r.exit_code, 0) << flags << ": " << r.err;
            EXPECT_EQ(r.err.rfind("raster: warning: ", 0), 0u) << flags << ": " << r.err;
            EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
            EXPECT_NE(r.err.find(why), std::string::npos) << flags << ": " << r.err;
            EXPECT_EQ(png_size(scratch() / "black.png"), std::make_pair(32, 24));
        }
    }
    // A picture with something in it is silent.
    Outcome r = raster("render --size 32x24 --out " + png("box.png"));
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_TRUE(r.err.empty()) << r.err;
}

// Each class of bad input: exit 2, exactly one line on stderr naming the
// problem, no crash.
TEST(Cli, BadInputExitsTwoWithOneLine) {
    const std::string out = " --out " + png("bad.png");
    const std::pair<std::string, std::string> cases[] = {
        {"render --bogus 1" + out, "bogus"},
        {"render --yaw abc" + out, "--yaw"},
        {"render --yaw 1e99" + out, "--yaw"},
        {"render --yaw nan" + out, "--yaw"},
        {"render --cam 1,2" + out, "--cam"},
        {"render --cam 1,2,3,4" + out, "--cam"},
        {"render --light 1,,3" + out, "--light"},
        {"render --light-power x" + out, "--light-power"},
        {"render --focal -3" + out, "--focal"},
        {"render --near 0" + out, "--near"},
        {"render --size 0x10" + out, "--size"},
        {"render --size 16385x10" + out, "--size"},
        {"render --size 10x" + out, "--size"},
        {"render --size big" + out, "--size"},
        {"render --size 99999999999x10" + out, "--size"},
        {"render --scene nowhere" + out, "nowhere"},
        {"render --scene sphere-grid:0" + out, "sphere-grid"},
        {"render --scene sphere-grid:x" + out, "sphere-grid"},
        {"render --mode shiny" + out, "--mode"},
        {"render --encoding gamma" + out, "--encoding"},
        {"render --path gpu" + out, "--path"},
        {"render --threads 0" + out, "--threads"},
        {"render --threads two" + out, "--threads"},
        {"render --tile 4" + out, "--tile"},
        {"render --frames 0" + out, "--frames"},
        {"render --out /nonexistent-dir/x.png", "/nonexistent-dir/x.png"},
        {"render --out '" + scratch().string() + "'", scratch().string()},
        {"render --out " + png("ok.png") + " --depth-out /nonexistent-dir/d.raw", "/nonexistent-dir/d.raw"},
        // Both renamed onto one file: the depth floats would end up under the PNG's name.
        {"render --out " + png("same.png") + " --depth-out " + png("same.png"), "is the same file as --out"},
        {"render --out " + png("same.png") + " --depth-out '" + (scratch() / "." / "same.png").string() + "'", "same file"},
        {"render", "--out"},
        {"", ""},
        {"paint" + out, "paint"},
    };
    for (const auto& [args, mention] : cases) {
        Outcome r = raster(args);
        EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
        EXPECT_NE(r.err.find(mention), std::string::npos) << args << " should mention '" << mention << "': " << r.err;
        EXPECT_TRUE(r.out.empty()) << args;
    }
}

}  // namespace
