// The file sandbox (scenes/gltf_io.*): a buffer or image URI never reads a
// file outside the scene file's folder, whatever its spelling, and nothing
// outside is even opened (watched with inotify). Also Git LFS pointers, and
// messages that never put raw file bytes on stderr.
#include <sys/inotify.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "gltf_builder.h"
#include "scenes/gltf.h"
#include "test_util.h"
#include "scenes/gltf_io.h"

namespace raster {
namespace {

using test::GltfBuilder;
namespace fs = std::filesystem;

// Positions a different triangle from kTrianglePositions: if these bytes were
// ever drawn, the scene would have a vertex at x = 7.
const std::vector<float> kSecretPositions = {7, 7, 7, 8, 7, 7, 7, 8, 7};

// Reports whether anything opened or read `path` since the watch began.
class OpenWatch {
public:
    explicit OpenWatch(const fs::path& path) : fd_(inotify_init1(IN_NONBLOCK | IN_CLOEXEC)) {
        EXPECT_GE(fd_, 0);
        EXPECT_GE(inotify_add_watch(fd_, path.c_str(), IN_OPEN | IN_ACCESS), 0) << path;
    }
    ~OpenWatch() { close(fd_); }
    bool touched() const {
        alignas(inotify_event) char events[4096];
        return read(fd_, events, sizeof events) > 0;
    }

private:
    int fd_;
};

// A folder `root` with the secret outside `root/model`, where the scene goes.
struct Layout {
    fs::path root, model, secret;
};
Layout make_layout(const std::string& test) {
    Layout l;
    l.root = test::test_folder(test);
    l.model = l.root / "model";
    l.secret = l.root / "secret.bin";
    fs::create_directories(l.model);
    test::write_bytes(l.secret, kSecretPositions.data(), kSecretPositions.size() * sizeof(float));
    return l;
}

GltfBuilder triangle() {
    GltfBuilder b;
    b.add_mesh_node({{"attributes", {{"POSITION", b.add_floats(test::kTrianglePositions, "VEC3", 3)}}}});
    return b;
}

// Writes the triangle with its buffer at `uri` (and the real bytes in
// model/scene.bin, so that a URI which resolves there would load).
fs::path write_scene_with_buffer_uri(const Layout& l, const std::string& uri) {
    GltfBuilder b = triangle();
    b.write_with_bin(l.model / "scene.gltf", "scene.bin");
    b.set_buffer_uri(uri, b.bin.size());
    test::write_text(l.model / "scene.gltf", b.json.dump());
    return l.model / "scene.gltf";
}

std::string error_for(const fs::path& path) {
    try {
        GltfLoad loaded = read_gltf_file(path.string(), {});
        std::string where;
        for (const Triangle& t : test::triangles_of(loaded.scene)) where += std::to_string(t.pos[0].x) + " ";
        ADD_FAILURE() << path << " loaded (triangles at x = " << where << ")";
    } catch (const SceneError& e) {
        return e.what();
    }
    return {};
}

void expect_contains(const std::string& message, const std::string& phrase) {
    EXPECT_NE(message.find(phrase), std::string::npos) << "expected '" << phrase << "' in: " << message;
}

// Every byte a printable ASCII character: the inputs here quote nothing else.
bool printable_ascii(const std::string& text) {
    for (char c : text)
        if (c < 0x20 || c > 0x7E) return false;
    return true;
}

void expect_ends_with(const std::string& message, const std::string& ending) {
    EXPECT_TRUE(message.size() >= ending.size() && message.compare(message.size() - ending.size(), ending.size(), ending) == 0)
        << "expected the message to end with '" << ending << "': " << message;
}

// The load fails with a message ending in `ending`, and the secret is never opened.
void expect_refused(const Layout& l, const fs::path& scene, const std::string& ending) {
    OpenWatch watch(l.secret);
    std::string message = error_for(scene);
    expect_ends_with(message, ending);
    EXPECT_TRUE(printable_ascii(message)) << message;
    EXPECT_FALSE(watch.touched()) << "the secret was opened for: " << message;
}

TEST(GltfSandbox, TheWatchSeesAnOpen) {
    Layout l = make_layout("watch");
    OpenWatch watch(l.secret);
    std::ifstream in(l.secret);
    EXPECT_TRUE(watch.touched());
}

TEST(GltfSandbox, ControlTheBufferBesideTheSceneLoads) {
    Layout l = make_layout("control");
    GltfLoad loaded = read_gltf_file(write_scene_with_buffer_uri(l, "scene.bin").string(), {});
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    EXPECT_EQ(test::triangle_at(loaded.scene, 0).pos[1].x, 1.0f);
}

struct Spelling {
    const char* uri;  // "{ROOT}" is replaced by the layout's root folder
    const char* phrase;
};

TEST(GltfSandbox, NoSpellingOfAnOutsidePathIsRead) {
    // Each phrase is the message's ending: which rule refused the URI.
    const Spelling spellings[] = {
        {"../secret.bin", "escapes the scene file's folder"},
        {"../nothing.bin", "escapes the scene file's folder"},
        {"sub/../../secret.bin", "escapes the scene file's folder"},
        {"%2e%2e/secret.bin", "escapes the scene file's folder"},
        {"%2E%2E/secret.bin", "escapes the scene file's folder"},
        {".%2e/secret.bin", "escapes the scene file's folder"},
        {"..%2fsecret.bin", "contains a percent-encoded '/'"},
        {"%2e%2e%2Fsecret.bin", "contains a percent-encoded '/'"},
        {"..\\secret.bin", "contains a backslash (URIs separate folders with '/')"},
        {"..%5csecret.bin", "contains a percent-encoded backslash"},
        {"..%5Csecret.bin", "contains a percent-encoded backslash"},
        {"{ROOT}/secret.bin", "is an absolute path (only paths relative to the scene's folder)"},
        {"%2F{ROOT}/secret.bin", "contains a percent-encoded '/'"},
        {"//localhost{ROOT}/secret.bin", "is an absolute path (only paths relative to the scene's folder)"},
        {"file://{ROOT}/secret.bin", "file: URIs are not allowed (only paths relative to the scene's folder)"},
        {"file:{ROOT}/secret.bin", "file: URIs are not allowed (only paths relative to the scene's folder)"},
        {"FILE:///{ROOT}/secret.bin", "file: URIs are not allowed (only paths relative to the scene's folder)"},
        {"file:../secret.bin", "file: URIs are not allowed (only paths relative to the scene's folder)"},
        {"http://localhost/secret.bin", "URI scheme 'http:' is not supported (only files in the scene's folder)"},
        // The issue's attack: lexically inside (the ".." after the NUL removes
        // "secret.bin\0"), but a C string stops at the NUL.
        {"../secret.bin%00/../model/scene.bin", "contains a NUL byte (%00)"},
        {"sub/x%00/../../scene.bin", "contains a NUL byte (%00)"},
        // tinygltf's own decoder reads a malformed %zz as a NUL byte.
        {"../secret.bin%zz/../model/scene.bin", "malformed percent-encoding at byte 13"},
        {"scene.bin%", "malformed percent-encoding at byte 9"},
        {"scene.bin%4", "malformed percent-encoding at byte 9"},
        {"%0ascene.bin", "contains a percent-encoded control character"},
    };
    for (const Spelling& s : spellings) {
        Layout l = make_layout("spelling");
        fs::create_directories(l.model / "sub");
        std::string uri = s.uri;
        if (size_t at = uri.find("{ROOT}"); at != std::string::npos) uri.replace(at, 6, l.root.string());
        SCOPED_TRACE(uri);
        expect_refused(l, write_scene_with_buffer_uri(l, uri), s.phrase);
    }
}

std::string slurp(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(GltfSandbox, RawNulAndControlBytesInTheJsonString) {
    Layout l = make_layout("raw_nul");
    // JSON's \u0000 puts a real NUL byte in the string tinygltf sees.
    std::string uri = "../secret.bin";
    uri += '\0';
    uri += "/../model/scene.bin";
    expect_refused(l, write_scene_with_buffer_uri(l, uri), "contains a NUL byte");
    expect_refused(l, write_scene_with_buffer_uri(l, "scene\x1b[2J.bin"), "control character");
    // A raw (unescaped) NUL inside the JSON string is not JSON at all.
    fs::path scene = write_scene_with_buffer_uri(l, "../secret.bin@/../model/scene.bin");
    std::string text = slurp(scene);
    text[text.find('@')] = '\0';
    test::write_text(scene, text);
    OpenWatch watch(l.secret);
    expect_contains(error_for(scene), "invalid JSON");
    EXPECT_FALSE(watch.touched());
}

TEST(GltfSandbox, ImageUrisFollowTheSameRules) {
    for (const char* uri : {"../secret.bin", "%2e%2e/secret.bin", "..%5csecret.bin", "file:../secret.bin",
                            "../secret.bin%00/../model/x.png"}) {
        SCOPED_TRACE(uri);
        Layout l = make_layout("image_uri");
        GltfBuilder b = triangle();
        b.json["images"] = {{{"uri", uri}}};
        b.write_embedded(l.model / "scene.gltf");
        OpenWatch watch(l.secret);
        std::string message = error_for(l.model / "scene.gltf");
        expect_contains(message, "images[0].uri");
        EXPECT_FALSE(watch.touched());
    }
}

TEST(GltfSandbox, PercentEncodingAndPlusAreDecodedAsRfc3986Says) {
    // "sc%65ne.bin" is scene.bin; "a+b.bin" is a file with a plus sign (not
    // "a b.bin", as tinygltf's form decoding would have it).
    Layout l = make_layout("decoding");
    GltfBuilder b = triangle();
    b.write_with_bin(l.model / "scene.gltf", "a+b.bin");
    test::write_bytes(l.model / "a b.bin", kSecretPositions.data(), kSecretPositions.size() * sizeof(float));
    GltfLoad loaded = read_gltf_file((l.model / "scene.gltf").string(), {});
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    EXPECT_EQ(test::triangle_at(loaded.scene, 0).pos[1].x, 1.0f) << "read 'a b.bin' instead of 'a+b.bin'";

    fs::rename(l.model / "a+b.bin", l.model / "scene.bin");
    for (const char* uri : {"sc%65ne.bin", "./scene.bin", "sub/../scene.bin", "sub//../scene.bin"}) {
        SCOPED_TRACE(uri);
        fs::create_directories(l.model / "sub");
        loaded = read_gltf_file(write_scene_with_buffer_uri(l, uri).string(), {});
        ASSERT_EQ(loaded.scene.triangle_count(), 1u);
        EXPECT_EQ(test::triangle_at(loaded.scene, 0).pos[1].x, 1.0f);
    }
}

TEST(GltfSandbox, TwoBuffersNamingOneFileBothGetItsBytes) {
    Layout l = make_layout("shared_file");
    GltfBuilder b = triangle();
    b.write_with_bin(l.model / "scene.gltf", "scene.bin");
    b.json["buffers"].push_back(b.json["buffers"][0]);
    b.json["buffers"][1]["uri"] = "./scene.bin";  // another spelling of the same file
    b.json["bufferViews"][0]["buffer"] = 1;
    b.json["buffers"].push_back(b.json["buffers"][0]);  // and the same spelling twice
    test::write_text(l.model / "scene.gltf", b.json.dump());
    GltfLoad loaded = read_gltf_file((l.model / "scene.gltf").string(), {});
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    EXPECT_EQ(test::triangle_at(loaded.scene, 0).pos[1].x, 1.0f);
}

TEST(GltfSandbox, UrisTinygltfWouldConfuseAreRefused) {
    // tinygltf asks for "a b.bin" for both; they are different files.
    Layout l = make_layout("confused");
    GltfBuilder b = triangle();
    b.write_with_bin(l.model / "scene.gltf", "a b.bin");
    test::write_bytes(l.model / "a+b.bin", kSecretPositions.data(), kSecretPositions.size() * sizeof(float));
    b.json["buffers"].push_back(b.json["buffers"][0]);
    b.json["buffers"][0]["uri"] = "a+b.bin";
    test::write_text(l.model / "scene.gltf", b.json.dump());
    expect_ends_with(error_for(l.model / "scene.gltf"),
                     "buffers[1].uri 'a b.bin': tinygltf would read it as the same file as another URI ('+' is a space to it)");
}

TEST(GltfSandbox, SymlinkInsideTheFolderPointingOut) {
    Layout l = make_layout("link_out");
    fs::create_symlink(l.secret, l.model / "link.bin");
    expect_refused(l, write_scene_with_buffer_uri(l, "link.bin"), "escapes the scene file's folder through a symbolic link");
    // A linked folder, and a path that is inside only when read lexically:
    // "out/../secret.bin" goes through out's target, as the kernel would.
    fs::create_directories(l.root / "elsewhere");
    fs::create_symlink(l.root, l.model / "up");
    fs::create_symlink(l.root / "elsewhere", l.model / "out");
    test::write_bytes(l.model / "secret.bin", test::kTrianglePositions.data(), 36);  // the lexical decoy
    expect_refused(l, write_scene_with_buffer_uri(l, "up/secret.bin"), "through a symbolic link");
    expect_refused(l, write_scene_with_buffer_uri(l, "out/../secret.bin"), "through a symbolic link");
}

TEST(GltfSandbox, SymlinkInsideTheFolderStayingInsideIsFollowed) {
    Layout l = make_layout("link_in");
    fs::create_directories(l.model / "data");
    GltfBuilder b = triangle();
    b.write_with_bin(l.model / "scene.gltf", "data/real.bin");
    fs::create_symlink("data/real.bin", l.model / "alias.bin");
    GltfLoad loaded = read_gltf_file(write_scene_with_buffer_uri(l, "alias.bin").string(), {});
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    EXPECT_EQ(test::triangle_at(loaded.scene, 0).pos[1].x, 1.0f);
}

TEST(GltfSandbox, SymlinkLoopsHaveTheirOwnMessage) {
    Layout l = make_layout("loop");
    fs::create_symlink("loop.bin", l.model / "loop.bin");
    fs::create_symlink("b.bin", l.model / "a.bin");
    fs::create_symlink("a.bin", l.model / "b.bin");
    expect_refused(l, write_scene_with_buffer_uri(l, "loop.bin"), "a loop of symbolic links");
    expect_refused(l, write_scene_with_buffer_uri(l, "a.bin"), "a loop of symbolic links");
    // The scene file itself.
    fs::create_symlink("self.gltf", l.model / "self.gltf");
    expect_contains(error_for(l.model / "self.gltf"), "a loop of symbolic links");
}

TEST(GltfSandbox, DanglingLinkFifoAndFolderAreNotFiles) {
    Layout l = make_layout("not_files");
    fs::create_symlink(l.root / "nowhere.bin", l.model / "dangling.bin");
    expect_refused(l, write_scene_with_buffer_uri(l, "dangling.bin"), "no such file in the scene file's folder");
    // Opening a FIFO would block for ever without a writer.
    ASSERT_EQ(mkfifo((l.model / "fifo.bin").c_str(), 0600), 0);
    expect_refused(l, write_scene_with_buffer_uri(l, "fifo.bin"), "not a regular file");
    fs::create_directories(l.model / "folder.bin");
    expect_refused(l, write_scene_with_buffer_uri(l, "folder.bin"), "not a regular file");
    expect_refused(l, write_scene_with_buffer_uri(l, "."), "names the folder itself, not a file");
}

TEST(GltfSandbox, SceneReachedThroughASymlinkFindsItsOwnBin) {
    // real/scene.gltf + real/scene.bin; links/link.gltf -> real/scene.gltf,
    // with a decoy links/scene.bin beside the link.
    fs::path root = test::test_folder("scene_link");
    fs::create_directories(root / "real");
    fs::create_directories(root / "links");
    GltfBuilder b = triangle();
    b.write_with_bin(root / "real" / "scene.gltf", "scene.bin");
    test::write_bytes(root / "links" / "scene.bin", kSecretPositions.data(), kSecretPositions.size() * sizeof(float));
    fs::create_symlink("../real/scene.gltf", root / "links" / "link.gltf");
    OpenWatch decoy(root / "links" / "scene.bin");
    GltfLoad loaded = read_gltf_file((root / "links" / "link.gltf").string(), {});
    ASSERT_EQ(loaded.scene.triangle_count(), 1u);
    EXPECT_EQ(test::triangle_at(loaded.scene, 0).pos[1].x, 1.0f);
    EXPECT_FALSE(decoy.touched());
    EXPECT_EQ(loaded.scene.name, "link.gltf");
}

TEST(GltfSandbox, MissingBinIsAnErrorAndMissingImageAWarning) {
    Layout l = make_layout("missing");
    expect_refused(l, write_scene_with_buffer_uri(l, "gone.bin"), "buffers[0].uri 'gone.bin': no such file in the scene file's folder");
    GltfBuilder b = triangle();
    b.json["images"] = {{{"uri", "gone.png"}}};
    b.write_embedded(l.model / "scene.gltf");
    EXPECT_NO_THROW(read_gltf_file((l.model / "scene.gltf").string(), {}));
}

TEST(GltfSandbox, NothingIsLookedUpInTheCurrentDirectory) {
    // tinygltf tries "./" + URI after the base folder: never ours to answer.
    Layout l = make_layout("cwd");
    fs::path old = fs::current_path();
    fs::current_path(l.root);
    expect_refused(l, write_scene_with_buffer_uri(l, "secret.bin"), "no such file in the scene file's folder");
    fs::current_path(old);
}

TEST(GltfSandbox, MemoryLoadingReadsNoExternalFile) {
    Layout l = make_layout("memory");
    GltfBuilder b = triangle();
    b.set_buffer_uri(l.secret.string(), 36);
    std::string text = b.json.dump();
    b.set_buffer_uri("secret.bin", 36);
    std::string relative = b.json.dump();
    OpenWatch watch(l.secret);
    for (const std::string& t : {text, relative}) {
        fs::path old = fs::current_path();
        fs::current_path(l.root);
        EXPECT_THROW(read_gltf_memory(reinterpret_cast<const uint8_t*>(t.data()), t.size(), "mem.gltf", {}), SceneError);
        fs::current_path(old);
    }
    EXPECT_FALSE(watch.touched());
}

// ---------------------------------------------------------------------------
// Git LFS pointers.

const char kLfsPointer[] =
    "version https://git-lfs.github.com/spec/v1\n"
    "oid sha256:4d7a214614ab2935c943f9e0ff69d22eadbb8f32b1258daaa5e2ca24d17e2393\n"
    "size 12345\n";

TEST(GltfLfs, PointerInsteadOfTheBin) {
    Layout l = make_layout("lfs_bin");
    fs::path scene = write_scene_with_buffer_uri(l, "scene.bin");
    test::write_text(l.model / "scene.bin", kLfsPointer);
    expect_contains(error_for(scene), "buffers[0].uri 'scene.bin' is a Git LFS pointer, not the file itself");
}

TEST(GltfLfs, PointerInsteadOfTheSceneFile) {
    fs::path dir = test::test_folder("lfs_scene");
    for (const char* name : {"scene.glb", "scene.gltf"}) {
        test::write_text(dir / name, kLfsPointer);
        std::string message = error_for(dir / name);
        expect_contains(message, std::string(name) + ": the file is a Git LFS pointer, not the file itself");
    }
}

TEST(GltfLfs, PointerInsteadOfTheImage) {
    Layout l = make_layout("lfs_image");
    GltfBuilder b = triangle();
    b.json["images"] = {{{"uri", "texture.png"}}};
    b.write_embedded(l.model / "scene.gltf");
    test::write_text(l.model / "texture.png", kLfsPointer);
    expect_contains(error_for(l.model / "scene.gltf"), "images[0].uri 'texture.png' is a Git LFS pointer");
}

TEST(GltfLfs, DetectionNeedsTheFirstLine) {
    const std::string pointer = kLfsPointer;
    auto bytes = [](const std::string& s) { return reinterpret_cast<const uint8_t*>(s.data()); };
    EXPECT_TRUE(gltf::is_lfs_pointer(bytes(pointer), pointer.size()));
    const std::string later = " " + pointer;  // not the first line
    EXPECT_FALSE(gltf::is_lfs_pointer(bytes(later), later.size()));
    const std::string big = pointer + std::string(2000, 'x');  // LFS pointers are under 1024 bytes
    EXPECT_FALSE(gltf::is_lfs_pointer(bytes(big), big.size()));
}

// ---------------------------------------------------------------------------
// Messages never carry raw bytes of the file.

TEST(GltfMessages, EmptyObjectGetsContext) {
    fs::path dir = test::test_folder("empty_object");
    for (const char* text : {"{}", "[]", "5", "\"glTF\"", "null", "{\"scenes\": []}"}) {
        SCOPED_TRACE(text);
        test::write_text(dir / "scene.gltf", text);
        std::string message = error_for(dir / "scene.gltf");
        expect_contains(message, "not a glTF file");
        EXPECT_EQ(message.find("too short"), std::string::npos) << message;
    }
    test::write_text(dir / "scene.gltf", "{\"asset\": 2}");
    expect_contains(error_for(dir / "scene.gltf"), "asset: expected an object, got 2");
    test::write_text(dir / "scene.gltf", "{\"asset\": {\"version\": \"1.0\"}}");
    expect_contains(error_for(dir / "scene.gltf"), "asset.version: glTF \"1.0\" is not supported");
}

TEST(GltfMessages, NonUtf8AndControlBytesAreEscaped) {
    fs::path dir = test::test_folder("non_utf8");
    GltfBuilder b = triangle();
    b.json["asset"]["generator"] = "@";
    std::string text = b.embedded_text();
    const std::string nasty[] = {"\xff\xfe", "\x1b[31mred", "\xc0\xaf", "\xed\xa0\x80", std::string("a\0b", 3), "\x7f\x85"};
    for (const std::string& bytes : nasty) {
        std::string bad = text;
        bad.replace(bad.find("\"@\"") + 1, 1, bytes);
        test::write_text(dir / "scene.gltf", bad);
        std::string message = error_for(dir / "scene.gltf");
        expect_contains(message, "invalid JSON");
        EXPECT_TRUE(printable_ascii(message)) << message;
        // The same bytes in a GLB's JSON chunk.
        b.json["asset"]["generator"] = std::string(bytes.size(), '@');
        std::vector<uint8_t> glb = b.glb_bytes();
        std::string glb_text(glb.begin(), glb.end());
        size_t at = glb_text.find(std::string(bytes.size(), '@'));
        std::copy(bytes.begin(), bytes.end(), glb.begin() + static_cast<long>(at));
        test::write_bytes(dir / "scene.glb", glb.data(), glb.size());
        message = error_for(dir / "scene.glb");
        EXPECT_TRUE(printable_ascii(message)) << message;
        b.json["asset"]["generator"] = "@";
    }
}

TEST(GltfMessages, EscapedControlCharactersInWarningsToo) {
    GltfBuilder b = triangle();
    b.json["extensionsUsed"] = nlohmann::json::array({"EXT_\x1b[2J\xc3\xa9"});  // valid JSON (escaped by the dump), ESC and an e-acute
    fs::path dir = test::test_folder("warning_escape");
    b.write_embedded(dir / "scene.gltf");
    GltfLoad loaded = read_gltf_file((dir / "scene.gltf").string(), {});
    ASSERT_EQ(loaded.warnings.size(), 1u);
    expect_contains(loaded.warnings[0], "EXT_\\x1B[2J\xc3\xa9");  // ESC escaped, valid UTF-8 kept
}

TEST(GltfMessages, PrintableEscapesEveryNonPrintableByte) {
    EXPECT_EQ(gltf::printable("plain ASCII ~"), "plain ASCII ~");
    EXPECT_EQ(gltf::printable("a\xff" "b"), "a\\xFFb");
    EXPECT_EQ(gltf::printable(std::string("\0\n\t\x1b\x7f", 5)), "\\x00\\x0A\\x09\\x1B\\x7F");
    EXPECT_EQ(gltf::printable("\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80"), "\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80");  // é € 😀
    EXPECT_EQ(gltf::printable("\xc2\x85"), "\\xC2\\x85");          // C1 control NEL
    EXPECT_EQ(gltf::printable("\xc0\xaf"), "\\xC0\\xAF");          // overlong '/'
    EXPECT_EQ(gltf::printable("\xe0\x80\xaf"), "\\xE0\\x80\\xAF");  // overlong, 3 bytes
    EXPECT_EQ(gltf::printable("\xed\xa0\x80"), "\\xED\\xA0\\x80");  // surrogate
    EXPECT_EQ(gltf::printable("\xf4\x90\x80\x80"), "\\xF4\\x90\\x80\\x80");  // past U+10FFFF
    EXPECT_EQ(gltf::printable("\xe2\x82"), "\\xE2\\x82");          // cut short
    EXPECT_EQ(gltf::printable("\x80"), "\\x80");                  // stray continuation
}

// ---------------------------------------------------------------------------
// `raster render`: exit 2 and one printable line.

struct CliRun {
    int status = -1;
    std::string err;
};
CliRun render(const fs::path& scene) {
    fs::path dir = scene.parent_path();
    std::string command = std::string(RASTER_BIN) + " render --scene '" + scene.string() + "' --out '" +
                          (dir / "out.png").string() + "' 2> '" + (dir / "stderr.txt").string() + "' > /dev/null";
    int raw = std::system(command.c_str());
    CliRun run;
    run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    run.err = slurp(dir / "stderr.txt");
    return run;
}

void expect_one_line_exit_2(const fs::path& scene, const std::string& phrase) {
    CliRun run = render(scene);
    EXPECT_EQ(run.status, 2);
    ASSERT_FALSE(run.err.empty());
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << "not one line: " << run.err;
    EXPECT_TRUE(printable_ascii(run.err.substr(0, run.err.size() - 1))) << run.err;
    expect_contains(run.err, phrase);
}

TEST(GltfSandboxCli, EscapingUriExits2WithOneLine) {
    Layout l = make_layout("cli_escape");
    OpenWatch watch(l.secret);
    expect_one_line_exit_2(write_scene_with_buffer_uri(l, "../secret.bin%00/../model/scene.bin"), "NUL");
    expect_one_line_exit_2(write_scene_with_buffer_uri(l, "..%5csecret.bin"), "backslash");
    EXPECT_FALSE(watch.touched());
}

TEST(GltfSandboxCli, LfsPointerAndNonUtf8Exit2WithOneLine) {
    Layout l = make_layout("cli_lfs");
    fs::path scene = write_scene_with_buffer_uri(l, "scene.bin");
    test::write_text(l.model / "scene.bin", kLfsPointer);
    expect_one_line_exit_2(scene, "is a Git LFS pointer, not the file itself");
    test::write_text(scene, "{\"asset\": {\"version\": \"2.0\", \"generator\": \"\xff\x1b[2J\"}}");
    expect_one_line_exit_2(scene, "invalid JSON");
}

}  // namespace
}  // namespace raster
