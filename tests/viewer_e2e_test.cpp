// End to end: `raster view --script` runs headless under SDL's dummy (and
// offscreen) video driver, prints the camera flags, and `raster render` with
// those flags writes the very bytes of the viewer's screenshot.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;

struct Result {
    int rc = -1;
    std::string out, err;
    std::string last_line() const {
        std::istringstream in(out);
        std::string line, last;
        while (std::getline(in, line))
            if (!line.empty()) last = line;
        return last;
    }
};

fs::path work_dir() {
    fs::path d = fs::path(RASTER_TEST_WORK_DIR) / "viewer_e2e" /
                 ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// Runs `env raster args` in `dir`, capturing stdout and stderr.
Result run(const fs::path& dir, const std::string& env, const std::string& args) {
    const fs::path err = dir / "stderr.txt";
    std::string cmd = "cd '" + dir.string() + "' && " + env + " '" RASTER_EXE "' " + args + " 2> '" +
                      err.string() + "'";
    Result r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
    int status = pclose(p);
    r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.err = slurp(err);
    return r;
}

// Runs the script in the viewer (`scene_args` and `view_only` flags), renders
// its printed flags with `raster render` (`scene_args` and nothing else), and
// expects the two PNG files to be identical.
std::string expect_screenshot_reproduced(const std::string& driver, const std::string& scene_args,
                                         const std::string& view_only, const std::string& script) {
    const fs::path dir = work_dir();
    write(dir / "script.txt", script);
    Result v = run(dir, "SDL_VIDEODRIVER=" + driver,
                   "view " + scene_args + " " + view_only + " --script script.txt --print-camera");
    EXPECT_EQ(v.rc, 0) << v.err;
    const std::string flags = v.last_line();
    EXPECT_EQ(flags.rfind("--cam ", 0), 0u) << "last stdout line: " << flags;
    for (const char* f : {"--yaw ", "--pitch ", "--roll ", "--focal ", "--light ", "--light-power ",
                          "--indirect ", "--mode "})
        EXPECT_NE(flags.find(f), std::string::npos) << f << " missing from " << flags;
    Result r = run(dir, "", "render " + scene_args + " " + flags + " --out cli.png");
    EXPECT_EQ(r.rc, 0) << r.err;
    const std::string a = slurp(dir / "shot.png"), b = slurp(dir / "cli.png");
    EXPECT_GT(a.size(), 100u) << "no screenshot";
    EXPECT_TRUE(a == b) << "screenshot and raster render differ for " << flags;
    return flags;
}

const char* kTour =
    "# a tour of the box\n"
    "Up 0.5\n"
    "Left 0.3\n"
    "Up 0.4\n"
    "W 0.2\n"
    "Q 0.25\n"
    "D 0.3\n"
    "I 0.2\n"
    "U 0.1\n"
    "J 0.15\n";

TEST(ViewerEndToEnd, DummyDriverEveryMode) {
    for (int mode = 1; mode <= 5; ++mode) {
        std::string flags = expect_screenshot_reproduced(
            "dummy", "--scene cornell --size 200x150", "",
            std::string(kTour) + std::to_string(mode) + "\nscreenshot shot.png\n");
        const char* names[] = {"points", "wireframe", "flat", "vertex", "pixel"};
        EXPECT_NE(flags.find(std::string("--mode ") + names[mode - 1]), std::string::npos) << flags;
    }
}

TEST(ViewerEndToEnd, OffscreenDriver) {
    expect_screenshot_reproduced("offscreen", "--size 160x120", "", std::string(kTour) + "Right 0.7\nE 0.3\nscreenshot shot.png\n");
}

TEST(ViewerEndToEnd, ReferencePathAndThreadChanges) {
    // T and [ ] between frames; the screenshot (reference path, then tiled at
    // another thread count) still equals the CLI's default tiled render.
    expect_screenshot_reproduced("dummy", "--size 200x200", "--threads 1",
                                 std::string(kTour) + "T\nscreenshot shot.png\n");
    expect_screenshot_reproduced("dummy", "--size 200x200", "--threads 1 --tile 16",
                                 std::string(kTour) + "]\n]\n]\nDown 0.2\nscreenshot shot.png\n[\n");
}

TEST(ViewerEndToEnd, StartsFromGivenFlags) {
    // No movement: the printed flags are the given ones, read back exactly.
    const std::string given = "--cam 0.1,-0.2,-2.5 --yaw 0.25 --pitch -0.125 --roll 0.5 --focal 123.5 "
                              "--light 0.2,-0.4,-0.6 --light-power 2,1,0.5 --indirect 0.25 --near 0.01 --mode vertex";
    std::string flags = expect_screenshot_reproduced("dummy", "--size 180x120", given, "screenshot shot.png\n");
    EXPECT_EQ(flags, "--cam 0.1,-0.2,-2.5 --yaw 0.25 --pitch -0.125 --roll 0.5 --focal 123.5 --light "
                     "0.2,-0.4,-0.6 --light-power 2,1,0.5 --indirect 0.25,0.25,0.25 --near 0.01 --mode vertex "
                     "--encoding linear");
    // Then moved from there, and R back to it.
    expect_screenshot_reproduced("dummy", "--size 180x120", given, std::string(kTour) + "Up 0.3\nscreenshot shot.png\n");
    std::string reset = expect_screenshot_reproduced("dummy", "--size 180x120", given,
                                                     std::string(kTour) + "3\nR\nscreenshot shot.png\n");
    EXPECT_EQ(reset, flags);
}

TEST(ViewerEndToEnd, OtherScene) {
    expect_screenshot_reproduced("dummy", "--scene sphere-grid:3 --size 160x160", "",
                                 "Down 1\nRight 0.2\nS 0.1\nscreenshot shot.png\n");
}

TEST(ViewerEndToEnd, GltfSceneViews) {
    // A scene that proposes its own view (automatic framing, a glTF camera):
    // the viewer starts from it, decomposed into angles, and prints flags
    // that reproduce what it showed.
    const fs::path samples = fs::path(RASTER_SHARED_DIR) / "gltf-samples";
    const fs::path duck = samples / "Duck" / "glTF" / "Duck.gltf";
    const fs::path cameras = samples / "Cameras" / "glTF" / "Cameras.gltf";
    if (!fs::exists(duck) || !fs::exists(cameras)) GTEST_SKIP() << "no glTF samples in " << samples;
    std::string still = expect_screenshot_reproduced("dummy", "--scene '" + duck.string() + "' --size 160x120", "",
                                                     "screenshot shot.png\n");
    EXPECT_NE(still.find("--yaw 0 --pitch 0 --roll 0 "), std::string::npos) << still;
    expect_screenshot_reproduced("dummy", "--scene '" + duck.string() + "' --size 160x120", "",
                                 "Up 0.2\nLeft 0.3\nO 0.2\nscreenshot shot.png\n");
    expect_screenshot_reproduced("dummy", "--scene '" + cameras.string() + "' --camera 0 --size 160x120", "",
                                 "Down 0.5\nS 0.2\nscreenshot shot.png\n");
}

TEST(ViewerEndToEnd, EarlierScreenshotsAndPNamedFiles) {
    const fs::path dir = work_dir();
    write(dir / "script.txt", "screenshot start.png\nUp 0.5\nP\nEscape\nUp 1\nscreenshot never.png\n");
    Result v = run(dir, "SDL_VIDEODRIVER=dummy", "view --size 120x90 --script script.txt --print-camera");
    ASSERT_EQ(v.rc, 0) << v.err;
    EXPECT_TRUE(fs::exists(dir / "start.png"));
    EXPECT_TRUE(fs::exists(dir / "raster-view-001.png"));
    EXPECT_FALSE(fs::exists(dir / "never.png")) << "Escape ends the script";
    // The P shot is the final view (Escape came right after it).
    Result r = run(dir, "", "render --size 120x90 " + v.last_line() + " --out cli.png");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_TRUE(slurp(dir / "raster-view-001.png") == slurp(dir / "cli.png"));
    EXPECT_FALSE(slurp(dir / "start.png") == slurp(dir / "cli.png"));
    // Without --print-camera there are no flags at the end.
    Result quiet = run(dir, "SDL_VIDEODRIVER=dummy", "view --size 120x90 --script script.txt");
    EXPECT_EQ(quiet.rc, 0);
    EXPECT_NE(quiet.last_line().rfind("raster view: saved", 0), std::string::npos) << quiet.out;
}

void expect_usage_error(const std::string& script_text, const std::string& args, const std::string& needle) {
    const fs::path dir = work_dir();
    if (!script_text.empty()) write(dir / "script.txt", script_text);
    Result v = run(dir, "SDL_VIDEODRIVER=dummy", "view --size 64x64 " + args);
    EXPECT_EQ(v.rc, 2) << args;
    EXPECT_NE(v.err.find(needle), std::string::npos) << "stderr: " << v.err;
    EXPECT_EQ(std::count(v.err.begin(), v.err.end(), '\n'), 1) << "one line: " << v.err;
}

TEST(ViewerEndToEnd, BadInputIsOneLineAndExit2) {
    expect_usage_error("", "--script missing.txt --print-camera", "cannot read 'missing.txt'");
    expect_usage_error("Up 1\n\n# fine\nJump 2\n", "--script script.txt", "script.txt line 4:");
    expect_usage_error("Up x\n", "--script script.txt", "script.txt line 1:");
    expect_usage_error("screenshot /nonexistent-dir/a.png\n", "--script script.txt", "/nonexistent-dir/a.png");
    expect_usage_error("Up 1\n", "--script script.txt --threads 0", "--threads");
    expect_usage_error("Up 1\n", "--script script.txt --path fast", "--path");
    expect_usage_error("Up 1\n", "--script script.txt --yaw abc", "--yaw");
    // Interactive without a display would wait for keys no one can press.
    expect_usage_error("", "", "use --script");
}

}  // namespace
