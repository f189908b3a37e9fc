// Output files that appear only when complete: written to a temporary file
// beside the final name, renamed into place at the end, removed on failure,
// so a failed run never leaves an empty or truncated output behind. A
// symbolic link is followed (the file it names is replaced, not the link);
// an existing device or FIFO (/dev/null, a pipe) is written directly.
#pragma once

#include <cstddef>
#include <string>

namespace raster::cli {

// Case-insensitive suffix test for file names ("X.PNG" ends with ".png").
bool ends_with_ignoring_case(const std::string& name, const std::string& suffix);

// True when the two names reach the same file (through "./", "..", or a
// symbolic link): both outputs would be renamed onto it, the last one winning.
bool same_output(const std::string& a, const std::string& b);

class OutputFile {
public:
    // Creates the temporary file now, so an unwritable folder fails before
    // any rendering. Throws UsageError naming `flag` and `path`.
    OutputFile(std::string flag, std::string path);
    ~OutputFile();  // removes the temporary unless committed
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;

    // The temporary's name; it ends with the final name's extension, for
    // writers that choose a format by it.
    const std::string& temporary() const { return temp_; }
    const std::string& path() const { return path_; }
    // Appends to the temporary. Throws UsageError.
    void write(const void* data, size_t size);
    // Closes the temporary and renames it to the final name. Throws UsageError.
    void commit();
    [[noreturn]] void fail(const std::string& why) const;

private:
    std::string flag_, path_, temp_;
    std::string target_;   // what the rename replaces: path_, or the file its symbolic link names
    int fd_ = -1;
    bool direct_ = false;  // an existing device or FIFO: written in place, never renamed onto
    bool committed_ = false;
};

}  // namespace raster::cli
