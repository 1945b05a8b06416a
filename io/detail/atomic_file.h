// SPDX-License-Identifier: MPL-2.0
/// @file atomic_file.h
/// @brief Output file that appears at its final path only when complete (temp file + rename).
#pragma once

#include <cstdio>
#include <string>

namespace quadcrust::io::detail {

/// @brief Opens `<dir>/.<name>.tmp.<pid>` for writing; commit() flushes, closes and renames it to
/// the target. If destroyed without commit() (an exception), the temporary file is removed, so a
/// failed write never leaves a half-written output behind. The temporary file is also removed
/// when the process is stopped by SIGINT, SIGTERM or SIGHUP (handlers are installed on first use
/// unless the program set its own).
class AtomicFile {
public:
    /// @throw RuntimeError if the temporary file cannot be created.
    explicit AtomicFile(const std::string& path);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    std::FILE* handle() { return mFile; }
    void write(const void* data, std::size_t bytes);
    void write(const std::string& s) { write(s.data(), s.size()); }
    /// @throw RuntimeError if flushing or renaming fails (the target is then untouched).
    void commit();
    const std::string& path() const { return mPath; }

private:
    std::string mPath;
    std::string mTmp;
    std::FILE* mFile = nullptr;
    int mSlot = -1;
};

} // namespace quadcrust::io::detail
