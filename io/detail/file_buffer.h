// SPDX-License-Identifier: MPL-2.0
/// @file file_buffer.h
/// @brief Read-only view of a whole file in memory (mmap), so parsers run on one contiguous buffer.
#pragma once

#include <cstddef>
#include <string>

namespace quadcrust::io::detail {

/// @brief Maps a file read-only. Empty files give size() == 0 and a valid data() pointer.
/// @throw InputError if the file does not exist, is a directory or cannot be read.
class FileBuffer {
public:
    explicit FileBuffer(const std::string& path);
    ~FileBuffer();
    FileBuffer(const FileBuffer&) = delete;
    FileBuffer& operator=(const FileBuffer&) = delete;

    const char* data() const { return mData; }
    std::size_t size() const { return mSize; }

private:
    const char* mData = nullptr;
    std::size_t mSize = 0;
    bool mMapped = false;
};

} // namespace quadcrust::io::detail
