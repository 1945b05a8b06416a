// SPDX-License-Identifier: MPL-2.0
/// @file large_buffer.h
/// @brief Large arrays that are written once: backed by transparent huge pages where Linux
/// offers them. Shared by the binary readers and the statistics.
///
/// Why: on the project machine (a paravirtualised VM) first-touch page faults with 4 KiB pages
/// dominated the binary readers and the statistics — measured ~200 MB/s of fresh writes with
/// 4 KiB pages against ~2.8 GB/s with 2 MiB pages; binary STL 300 → 860 MB/s; statistics on 5M
/// triangles 0.45 s of 1.2 s in faults. The advice changes no content and failure is harmless.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace quadcrust::io::detail {

constexpr std::size_t kHugePage = std::size_t(2) << 20;

/// @brief Asks for huge pages on the 2 MiB-aligned interior of [p, p + bytes) (buffers of at
/// least 8 MiB only; smaller ones gain nothing). Untouched memory outside the interior is not
/// affected.
inline void adviseHugePages(const void* p, std::size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (bytes < 4 * kHugePage) return;
    const auto begin = reinterpret_cast<std::uintptr_t>(p);
    const std::uintptr_t b = (begin + kHugePage - 1) & ~std::uintptr_t(kHugePage - 1);
    const std::uintptr_t e = (begin + bytes) & ~std::uintptr_t(kHugePage - 1);
    if (e > b) ::madvise(reinterpret_cast<void*>(b), e - b, MADV_HUGEPAGE);
#else
    (void)p;
    (void)bytes;
#endif
}

/// @brief v.reserve(n), with huge pages advised for the new storage before it is touched.
template <typename T, typename A>
void reserveLarge(std::vector<T, A>& v, std::size_t n)
{
    if (n <= v.capacity()) return;
    v.reserve(n);
    adviseHugePages(v.data() + v.size(), (v.capacity() - v.size()) * sizeof(T));
}

/// @brief v.resize(n) of a vector about to be filled, with huge pages advised first.
template <typename T, typename A>
void resizeForFill(std::vector<T, A>& v, std::size_t n)
{
    reserveLarge(v, n);
    v.resize(n);
}

/// @brief A fixed-size zero-filled array of plain data. Large ones come straight from the
/// kernel (anonymous mmap: zero-filled for free, huge pages advised); small ones from calloc.
template <typename T>
class LargeArray {
    static_assert(std::is_trivially_copyable_v<T>, "LargeArray holds plain data only");

public:
    LargeArray() = default;
    explicit LargeArray(std::size_t n) { allocate(n); }
    LargeArray(std::size_t n, const T& value)
    {
        allocate(n);
        std::fill(mData, mData + n, value);
    }
    LargeArray(const LargeArray&) = delete;
    LargeArray& operator=(const LargeArray&) = delete;
    LargeArray(LargeArray&& o) noexcept { swap(o); }
    LargeArray& operator=(LargeArray&& o) noexcept
    {
        if (this != &o) {
            release();
            swap(o);
        }
        return *this;
    }
    ~LargeArray() { release(); }

    void swap(LargeArray& o) noexcept
    {
        std::swap(mData, o.mData);
        std::swap(mSize, o.mSize);
        std::swap(mBytes, o.mBytes);
        std::swap(mMapped, o.mMapped);
    }
    T* data() { return mData; }
    const T* data() const { return mData; }
    T& operator[](std::size_t i) { return mData[i]; }
    const T& operator[](std::size_t i) const { return mData[i]; }
    std::size_t size() const { return mSize; }

    void release()
    {
        if (!mData) return;
#ifdef __linux__
        if (mMapped) ::munmap(mData, mBytes);
        else
#endif
            std::free(mData);
        mData = nullptr;
        mSize = mBytes = 0;
        mMapped = false;
    }

private:
    void allocate(std::size_t n)
    {
        if (n > std::size_t(-1) / sizeof(T)) throw std::bad_alloc();
        mBytes = std::max<std::size_t>(n * sizeof(T), 1);
        void* p = nullptr;
#ifdef __linux__
        if (mBytes >= 4 * kHugePage) {
            p = ::mmap(nullptr, mBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
            if (p == MAP_FAILED) throw std::bad_alloc();
            adviseHugePages(p, mBytes);
            mMapped = true;
        }
#endif
        if (!p) p = std::calloc(1, mBytes);
        if (!p) throw std::bad_alloc();
        mData = static_cast<T*>(p);
        mSize = n;
    }

    T* mData = nullptr;
    std::size_t mSize = 0;
    std::size_t mBytes = 0;
    bool mMapped = false;
};

} // namespace quadcrust::io::detail
