// File access for the glTF loader: the scene file itself, and the sandbox
// through which tinygltf reads the buffers and images a file names. Every
// external file is checked and read here, BEFORE tinygltf runs; tinygltf's
// file callbacks only hand out those bytes. See docs/gltf.md ("External files").
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "scenes/gltf_problem.h"

namespace raster::gltf {

// Files over this are refused rather than read: it bounds the memory one
// file (the scene, a buffer, an image) can make a load allocate.
inline constexpr uint64_t kMaxFileBytes = uint64_t(1) << 30;

// A Git LFS pointer (the small text file git leaves when the real content
// was never fetched): first line "version https://git-lfs.github.com/spec/v1".
bool is_lfs_pointer(const uint8_t* bytes, size_t size);

struct SceneFile {
    std::vector<uint8_t> bytes;
    std::filesystem::path folder;  // canonical: the real file's folder, symbolic links resolved
};
// Reads the scene file through its canonical path, so that a scene reached
// through a symbolic link finds its buffers and images beside the real file.
// Throws Problem.
SceneFile read_scene_file(const std::string& path);

// Why `uri` may not name a file in the scene's folder ("" if it may), with
// `path` set to its decoded relative path: percent-decoding is strict
// (RFC 3986: '%' and two hex digits; '+' is a plus sign), and a URI is
// refused if it holds a NUL or control byte or a backslash (raw or
// percent-encoded), a percent-encoded '/', a scheme (file:, http:, ...), an
// absolute path, or more ".." segments than folders above it.
std::string uri_problem(const std::string& uri, std::string& path);

// The file name tinygltf 2.7 passes to the callbacks for a URI (its
// dlib::urldecode: %XX decoded and, unlike RFC 3986, '+' read as a space),
// for a URI uri_problem accepted.
std::string tinygltf_spelling(const std::string& uri);

enum class UriUse { Buffer, Image };

// The external files one glTF file may read. Each URI is checked and its file
// read by admit(); tinygltf's callbacks (callbacks()) then answer only for
// the names admit() registered, with those bytes, so no path is ever
// interpreted twice (once by our checks, once by whoever opens it).
class FileSandbox {
public:
    // `folder` canonical, or empty for no external files at all (loading from memory).
    explicit FileSandbox(std::filesystem::path folder);

    // Checks `uri` (named `what` in messages, e.g. "buffers[0].uri") and
    // reads its file. Throws Problem for a URI that breaks a rule, leaves the
    // folder (symbolic links resolved), loops, is not a regular file, is too
    // large or is a Git LFS pointer; for a missing buffer file too. A missing
    // image, or a data URI tinygltf decodes itself, is left to tinygltf.
    void admit(const std::string& what, const std::string& uri, UriUse use);

    tinygltf::FsCallbacks callbacks();
    // The base folder to give tinygltf (the names it asks for start with it).
    std::string base_dir() const { return folder_.string(); }

private:
    struct Admitted {
        std::filesystem::path real;        // canonical
        std::vector<unsigned char> bytes;  // the file's content, read once
        int reads_left = 0;                // one per URI naming it; the last read takes the bytes
    };
    // The canonical file `relative` names, checked to lie inside the folder;
    // empty for a missing file that is not required. Throws Problem.
    std::filesystem::path resolve(const std::string& name, const std::string& relative, bool required) const;
    static bool exists(const std::string& path, void* self);
    static bool read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* self);

    std::filesystem::path folder_;
    std::map<std::string, Admitted> admitted_;  // by the path tinygltf will ask for
};

}  // namespace raster::gltf
