// SPDX-License-Identifier: MPL-2.0
/// @file atomic_file.cpp
/// @brief Temp-file-and-rename output.
#include "io/detail/atomic_file.h"

#include "io/errors.h"

#include <cerrno>
#include <cstring>
#include <unistd.h>

namespace quadcrust::io::detail {

AtomicFile::AtomicFile(const std::string& path) : mPath(path)
{
    const auto slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
    const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
    if (name.empty()) throw RuntimeError(path, "output path names a folder, not a file");
    mTmp = dir + "." + name + ".tmp." + std::to_string(::getpid());
    mFile = std::fopen(mTmp.c_str(), "wb");
    if (!mFile) throw RuntimeError(path, std::string("cannot create output: ") + std::strerror(errno));
    std::setvbuf(mFile, nullptr, _IOFBF, 1 << 20);
}

AtomicFile::~AtomicFile()
{
    if (mFile) {
        std::fclose(mFile);
        std::remove(mTmp.c_str());
    }
}

void AtomicFile::write(const void* data, std::size_t bytes)
{
    if (bytes && std::fwrite(data, 1, bytes, mFile) != bytes)
        throw RuntimeError(mPath, std::string("write failed: ") + std::strerror(errno));
}

void AtomicFile::commit()
{
    const bool ok = std::fflush(mFile) == 0 && ::fsync(::fileno(mFile)) == 0;
    const int err = errno;
    const bool closed = std::fclose(mFile) == 0;
    mFile = nullptr;
    if (!ok || !closed) {
        std::remove(mTmp.c_str());
        throw RuntimeError(mPath, std::string("write failed: ") + std::strerror(err));
    }
    if (std::rename(mTmp.c_str(), mPath.c_str()) != 0) {
        const int e = errno;
        std::remove(mTmp.c_str());
        throw RuntimeError(mPath, std::string("cannot move output into place: ") + std::strerror(e));
    }
}

} // namespace quadcrust::io::detail
