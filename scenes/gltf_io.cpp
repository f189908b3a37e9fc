#include "scenes/gltf_io.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace raster::gltf {

namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------
// Reading one regular file.

struct Fd {
    int fd = -1;
    ~Fd() {
        if (fd >= 0) ::close(fd);
    }
};

// Reads the file at `real` (canonical) into `out`; returns why not, or "".
// O_NOFOLLOW and the check of /proc's name for the open descriptor make sure
// the bytes come from `real` itself, even if the folder changed since it was
// resolved; O_NONBLOCK keeps a FIFO swapped in from blocking the open.
template <typename Bytes>
std::string read_regular_file(const fs::path& real, Bytes& out) {
    Fd file{::open(real.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK)};
    if (file.fd < 0)
        return errno == ELOOP ? "changed while being opened" : std::string("cannot be read: ") + std::strerror(errno);
    std::error_code ec;
    fs::path opened = fs::read_symlink("/proc/self/fd/" + std::to_string(file.fd), ec);
    if (!ec && opened != real) return "changed while being opened";
    struct stat info {};
    if (::fstat(file.fd, &info) != 0) return std::string("cannot be read: ") + std::strerror(errno);
    if (!S_ISREG(info.st_mode)) return "is not a regular file";
    if (static_cast<uint64_t>(info.st_size) > kMaxFileBytes) return "is larger than 1 GiB";
    out.resize(static_cast<size_t>(info.st_size));
    size_t done = 0;
    while (done < out.size()) {
        ssize_t got = ::read(file.fd, out.data() + done, out.size() - done);
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) return std::string("cannot be read: ") + std::strerror(errno);
        if (got == 0) break;  // the file shrank while being read: what is there is all there is
        done += static_cast<size_t>(got);
    }
    out.resize(done);
    return "";
}

// Component by component (never by string prefix: "/a/bc" is not in "/a/b").
bool strictly_inside(const fs::path& folder, const fs::path& candidate) {
    auto c = candidate.begin();
    for (auto f = folder.begin(); f != folder.end(); ++f, ++c)
        if (c == candidate.end() || *f != *c) return false;
    return c != candidate.end();
}

// ---------------------------------------------------------------------------
// URIs.

int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

bool is_control(unsigned char c) { return c < 0x20 || c == 0x7F; }

// RFC 3986's scheme ("ALPHA *( ALPHA / DIGIT / + / - / . )" then ':'),
// lower-cased, or "" for a relative reference.
std::string uri_scheme(const std::string& uri) {
    size_t colon = uri.find(':');
    if (colon == std::string::npos || colon == 0 || !std::isalpha(static_cast<unsigned char>(uri[0]))) return "";
    std::string scheme;
    for (size_t i = 0; i < colon; ++i) {
        unsigned char c = static_cast<unsigned char>(uri[i]);
        if (!std::isalnum(c) && c != '+' && c != '-' && c != '.') return "";
        scheme += static_cast<char>(std::tolower(c));
    }
    return scheme;
}

// Decodes %XX; `plus_is_space` for tinygltf's spelling. Returns why the
// encoding or what it decodes to is refused, or "".
std::string percent_decode(const std::string& uri, bool plus_is_space, std::string& out) {
    out.clear();
    for (size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '+' && plus_is_space) {
            out += ' ';
            continue;
        }
        if (uri[i] != '%') {
            out += uri[i];
            continue;
        }
        int high = i + 2 < uri.size() ? hex_digit(uri[i + 1]) : -1;
        int low = i + 2 < uri.size() ? hex_digit(uri[i + 2]) : -1;
        if (high < 0 || low < 0) return "malformed percent-encoding at byte " + std::to_string(i);
        const auto byte = static_cast<unsigned char>(high * 16 + low);
        if (byte == 0) return "contains a NUL byte (%00)";
        if (byte == '/') return "contains a percent-encoded '/'";
        if (byte == '\\') return "contains a percent-encoded backslash";
        if (is_control(byte)) return "contains a percent-encoded control character";
        out += static_cast<char>(byte);
        i += 2;
    }
    return "";
}

// ".." may climb back only as far as the folder ("a/../b" stays inside).
bool climbs_out(const std::string& path) {
    long depth = 0;
    size_t start = 0;
    while (start <= path.size()) {
        size_t end = std::min(path.find('/', start), path.size());
        std::string segment = path.substr(start, end - start);
        if (segment == "..") {
            if (--depth < 0) return true;
        } else if (!segment.empty() && segment != ".") {
            ++depth;
        }
        start = end + 1;
    }
    return false;
}

std::string quoted(const std::string& what, const std::string& uri) { return what + " '" + uri + "'"; }

}  // namespace

bool is_lfs_pointer(const uint8_t* bytes, size_t size) {
    // The LFS specification caps pointer files at 1024 bytes.
    static const char kFirstLine[] = "version https://git-lfs.github.com/spec/v1";
    const size_t n = sizeof kFirstLine - 1;
    return size <= 1024 && size >= n && std::memcmp(bytes, kFirstLine, n) == 0;
}

SceneFile read_scene_file(const std::string& path) {
    std::error_code ec;
    fs::file_status status = fs::status(path, ec);
    if (ec && ec.value() == ELOOP) fail("cannot open: a loop of symbolic links");
    if (ec || !fs::exists(status)) fail("cannot open: no such file");
    if (fs::is_directory(status)) fail("cannot open: is a directory");
    if (!fs::is_regular_file(status)) fail("cannot open: not a regular file");
    fs::path real = fs::canonical(path, ec);
    if (ec) fail("cannot open: " + ec.message());
    SceneFile file;
    if (std::string why = read_regular_file(real, file.bytes); !why.empty()) fail("the file " + why);
    if (file.bytes.empty()) fail("the file is empty");
    file.folder = real.parent_path();
    return file;
}

std::string uri_problem(const std::string& uri, std::string& path) {
    if (uri.empty()) return "is empty";
    for (char c : uri) {
        if (c == '\0') return "contains a NUL byte";
        if (is_control(static_cast<unsigned char>(c))) return "contains a control character";
        if (c == '\\') return "contains a backslash (URIs separate folders with '/')";
    }
    std::string scheme = uri_scheme(uri);
    if (scheme == "file") return "file: URIs are not allowed (only paths relative to the scene's folder)";
    if (scheme == "data") return "is a data: URI tinygltf cannot decode (base64 of a media type it knows)";
    if (!scheme.empty()) return "URI scheme '" + scheme + ":' is not supported (only files in the scene's folder)";
    if (uri[0] == '/') return "is an absolute path (only paths relative to the scene's folder)";
    if (std::string why = percent_decode(uri, false, path); !why.empty()) return why;
    if (climbs_out(path)) return "escapes the scene file's folder";
    return "";
}

std::string tinygltf_spelling(const std::string& uri) {
    std::string spelled;
    percent_decode(uri, true, spelled);
    return spelled;
}

FileSandbox::FileSandbox(fs::path folder) : folder_(std::move(folder)) {}

void FileSandbox::admit(const std::string& what, const std::string& uri, UriUse use) {
    if (uri.empty() || tinygltf::IsDataURI(uri)) return;  // not a file: tinygltf decides
    const bool required = use == UriUse::Buffer;
    // An image in a data: URI tinygltf does not decode (webp, say) is an
    // image it cannot load: it warns and the texture is dropped.
    if (!required && uri_scheme(uri) == "data") return;
    const std::string name = quoted(what, uri);
    std::string relative;
    if (std::string why = uri_problem(uri, relative); !why.empty()) fail(name + ": " + why);
    if (folder_.empty()) {
        if (required) fail(name + ": external files are not read when loading from memory");
        return;
    }
    fs::path real = resolve(name, relative, required);
    if (real.empty()) return;  // a missing image: tinygltf warns, the texture is dropped
    std::string key = tinygltf_spelling(uri);
    key = (base_dir().back() == '/' ? base_dir() : base_dir() + '/') + key;  // tinygltf's JoinPath
    Admitted& entry = admitted_[key];
    if (entry.reads_left > 0) {
        if (entry.real != real) fail(name + ": tinygltf would read it as the same file as another URI ('+' is a space to it)");
        ++entry.reads_left;
        return;
    }
    entry.real = real;
    if (std::string why = read_regular_file(real, entry.bytes); !why.empty()) fail(name + ": " + why);
    if (is_lfs_pointer(entry.bytes.data(), entry.bytes.size()))
        fail(name + " is a Git LFS pointer, not the file itself (git lfs pull fetches it)");
    entry.reads_left = 1;
}

fs::path FileSandbox::resolve(const std::string& name, const std::string& relative, bool required) const {
    std::error_code ec;
    // The path is built once, from the decoded bytes; canonical() follows
    // every link as the kernel would, and only its result is ever opened.
    fs::path real = fs::canonical(folder_ / fs::path(relative), ec);
    if (ec && ec.value() == ELOOP) fail(name + ": a loop of symbolic links");
    if (ec && (ec.value() == ENOENT || ec.value() == ENOTDIR)) {
        if (required) fail(name + ": no such file in the scene file's folder");
        return {};
    }
    if (ec) fail(name + ": " + ec.message());
    if (real == folder_) fail(name + ": names the folder itself, not a file");
    if (!strictly_inside(folder_, real)) fail(name + ": escapes the scene file's folder through a symbolic link");
    return real;
}

bool FileSandbox::exists(const std::string& path, void* self) {
    const auto& admitted = static_cast<FileSandbox*>(self)->admitted_;
    return admitted.count(path) != 0;
}

bool FileSandbox::read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* self) {
    auto& admitted = static_cast<FileSandbox*>(self)->admitted_;
    auto it = admitted.find(path);
    if (it == admitted.end() || it->second.reads_left == 0) {
        if (err) *err = "not a file the loader checked";
        return false;
    }
    if (--it->second.reads_left == 0) out->swap(it->second.bytes);
    else *out = it->second.bytes;
    return true;
}

namespace {
// No '~' or variable expansion (tinygltf's default runs wordexp on URIs).
std::string expand_nothing(const std::string& path, void*) { return path; }

bool write_nothing(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err = "writing is not allowed while loading";
    return false;
}
}  // namespace

tinygltf::FsCallbacks FileSandbox::callbacks() {
    return {&FileSandbox::exists, &expand_nothing, &FileSandbox::read, &write_nothing, this};
}

}  // namespace raster::gltf
