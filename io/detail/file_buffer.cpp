// SPDX-License-Identifier: MPL-2.0
/// @file file_buffer.cpp
/// @brief mmap-backed file view (POSIX).
#include "io/detail/file_buffer.h"

#include "io/errors.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace quadcrust::io::detail {

namespace {
const char kEmpty[1] = {0};
}

FileBuffer::FileBuffer(const std::string& path)
{
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw InputError(path, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        const int err = errno;
        ::close(fd);
        throw InputError(path, std::string("cannot stat: ") + std::strerror(err));
    }
    if (S_ISDIR(st.st_mode)) {
        ::close(fd);
        throw InputError(path, "is a directory, not a file");
    }
    mSize = static_cast<std::size_t>(st.st_size);
    if (mSize == 0) {
        ::close(fd);
        mData = kEmpty;
        return;
    }
    void* p = ::mmap(nullptr, mSize, PROT_READ, MAP_PRIVATE, fd, 0);
    const int err = errno;
    ::close(fd);
    if (p == MAP_FAILED) throw InputError(path, std::string("cannot read: ") + std::strerror(err));
    ::madvise(p, mSize, MADV_SEQUENTIAL);
    mData = static_cast<const char*>(p);
    mMapped = true;
}

FileBuffer::~FileBuffer()
{
    if (mMapped) ::munmap(const_cast<char*>(mData), mSize);
}

} // namespace quadcrust::io::detail
