// `raster render` as users and other tools call it: outputs on success, and
// one line on stderr with exit code 2 for every class of bad input.
#include <sys/wait.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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

Outcome raster(const std::string& args) {
    fs::path out = scratch() / "stdout", err = scratch() / "stderr";
    std::ostringstream cmd;  // (not operator+ chains: GCC 12's -Wrestrict false positive)
    cmd << "'" << RASTER_BIN << "' " << args << " >'" << out.string() << "' 2>'" << err.string() << "' </dev/null";
    int status = std::system(cmd.str().c_str());
    Outcome r;
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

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
