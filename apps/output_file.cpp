#include "apps/output_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "apps/options.h"

namespace raster::cli {

namespace fs = std::filesystem;

bool ends_with_ignoring_case(const std::string& name, const std::string& suffix) {
    return name.size() >= suffix.size() &&
           std::equal(suffix.rbegin(), suffix.rend(), name.rbegin(), [](char a, char b) {
               return std::tolower(static_cast<unsigned char>(a)) == std::tolower(static_cast<unsigned char>(b));
           });
}

namespace {
// Temporaries tried before giving up: each name holds the process id and a
// counter, so only a stale file of a dead process with the same id collides.
constexpr int kTemporaryAttempts = 100;
// Bytes of the final name's stem kept in the temporary's name: with the
// ".part-PID-N" suffix and the extension it stays far below NAME_MAX (255),
// so any final name that fits gets a temporary that fits.
constexpr size_t kMaxStemInTemporary = 128;

// The file a rename must replace: the target of a symbolic link (renaming
// onto the link would replace the link, not the file it names).
fs::path rename_target(const fs::path& path) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(path, ec))) return path;
    fs::path target = fs::weakly_canonical(path, ec);
    return ec ? path : target;
}
}  // namespace

bool same_output(const std::string& a, const std::string& b) {
    std::error_code ec_a, ec_b;
    fs::path real_a = fs::weakly_canonical(rename_target(a), ec_a);
    fs::path real_b = fs::weakly_canonical(rename_target(b), ec_b);
    return !ec_a && !ec_b && real_a == real_b;
}

OutputFile::OutputFile(std::string flag, std::string path) : flag_(std::move(flag)), path_(std::move(path)) {
    std::error_code ec;
    if (path_.empty()) fail("no file name");
    const fs::path final_path = rename_target(path_);
    const fs::file_status status = fs::status(final_path, ec);
    if (fs::is_directory(status)) fail("is a directory");
    target_ = final_path.string();
    if (fs::exists(status) && !fs::is_regular_file(status)) {
        // A device, FIFO or socket (/dev/null, a pipe): written directly,
        // since renaming onto it would replace the device node itself.
        // O_NONBLOCK: a FIFO without a reader fails instead of hanging.
        fd_ = ::open(target_.c_str(), O_WRONLY | O_CLOEXEC | O_NONBLOCK);
        if (fd_ < 0) fail(errno == ENXIO ? "a FIFO that nobody reads" : std::strerror(errno));
        ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) & ~O_NONBLOCK);
        temp_ = target_;
        direct_ = true;
        return;
    }
    const fs::path folder = final_path.has_parent_path() ? final_path.parent_path() : fs::path(".");
    static int counter = 0;
    for (int attempt = 0; attempt < kTemporaryAttempts && fd_ < 0; ++attempt) {
        // Hidden, and ending in the final extension ("x.glb" -> ".x.part-PID-N.glb").
        std::string name = "." + final_path.stem().string().substr(0, kMaxStemInTemporary) + ".part-" +
                           std::to_string(::getpid()) + "-" + std::to_string(counter++) +
                           final_path.extension().string();
        temp_ = (folder / name).string();
        // 0666 before the umask, as fopen would create the final file.
        fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd_ < 0 && errno != EEXIST) break;
    }
    if (fd_ < 0) fail(std::strerror(errno));
}

OutputFile::~OutputFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_ && !direct_) ::unlink(temp_.c_str());
}

void OutputFile::fail(const std::string& why) const {
    throw UsageError(flag_ + ": cannot write '" + path_ + "': " + why);
}

void OutputFile::write(const void* data, size_t size) {
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        ssize_t n = ::write(fd_, p, size);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) fail(n < 0 ? std::strerror(errno) : "nothing written");
        p += n;
        size -= static_cast<size_t>(n);
    }
}

void OutputFile::commit() {
    int fd = fd_;
    fd_ = -1;
    if (fd >= 0 && ::close(fd) != 0) fail(std::strerror(errno));
    if (!direct_ && std::rename(temp_.c_str(), target_.c_str()) != 0) fail(std::strerror(errno));
    committed_ = true;
}

}  // namespace raster::cli
