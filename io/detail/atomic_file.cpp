// SPDX-License-Identifier: MPL-2.0
/// @file atomic_file.cpp
/// @brief Temp-file-and-rename output, with temporary files removed on SIGINT/SIGTERM/SIGHUP.
#include "io/detail/atomic_file.h"

#include "io/errors.h"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <mutex>
#include <unistd.h>

namespace quadcrust::io::detail {

namespace {

// Registry of temporary files that exist right now, readable from a signal handler: fixed slots
// of plain char arrays, each claimed with an atomic flag, so the handler needs no allocation.
constexpr int kSlots = 64;
constexpr std::size_t kPathMax = 4096;
struct Slot {
    std::atomic<int> used{0};
    char path[kPathMax];
};
Slot gSlots[kSlots];

extern "C" void removeTempFilesAndReraise(int sig)
{
    for (auto& s : gSlots)
        if (s.used.load(std::memory_order_acquire) == 1) ::unlink(s.path);
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

void installHandlersOnce()
{
    static std::once_flag once;
    std::call_once(once, [] {
        for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
            struct sigaction sa {};
            struct sigaction old {};
            ::sigaction(sig, nullptr, &old);
            if (old.sa_handler != SIG_DFL) continue; // respect a handler the host program set
            sa.sa_handler = removeTempFilesAndReraise;
            sigemptyset(&sa.sa_mask);
            ::sigaction(sig, &sa, nullptr);
        }
    });
}

int claimSlot(const std::string& path)
{
    if (path.size() + 1 > kPathMax) return -1;
    for (int i = 0; i < kSlots; ++i) {
        int expected = 0;
        if (gSlots[i].used.compare_exchange_strong(expected, 2)) {
            std::memcpy(gSlots[i].path, path.c_str(), path.size() + 1);
            gSlots[i].used.store(1, std::memory_order_release);
            return i;
        }
    }
    return -1; // more than kSlots outputs at once: still correct, just not cleaned on a signal
}

void releaseSlot(int i)
{
    if (i >= 0) gSlots[i].used.store(0, std::memory_order_release);
}

} // namespace

AtomicFile::AtomicFile(const std::string& path) : mPath(path)
{
    const auto slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
    const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
    if (name.empty()) throw RuntimeError(path, "output path names a folder, not a file");
    mTmp = dir + "." + name + ".tmp." + std::to_string(::getpid());
    installHandlersOnce();
    mSlot = claimSlot(mTmp);
    mFile = std::fopen(mTmp.c_str(), "wb");
    if (!mFile) {
        const int err = errno;
        releaseSlot(mSlot);
        throw RuntimeError(path, std::string("cannot create output: ") + std::strerror(err));
    }
    std::setvbuf(mFile, nullptr, _IOFBF, 1 << 20);
}

AtomicFile::~AtomicFile()
{
    if (mFile) {
        std::fclose(mFile);
        std::remove(mTmp.c_str());
    }
    releaseSlot(mSlot);
}

void AtomicFile::write(const void* data, std::size_t bytes)
{
    if (bytes && std::fwrite(data, 1, bytes, mFile) != bytes)
        throw RuntimeError(mPath, std::string("write failed: ") + std::strerror(errno));
}

void AtomicFile::commit()
{
    const bool ok = std::fflush(mFile) == 0;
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
