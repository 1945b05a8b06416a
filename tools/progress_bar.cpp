// SPDX-License-Identifier: MPL-2.0
/// @file progress_bar.cpp
/// @brief Terminal and log progress reporting.
#include "tools/progress_bar.h"

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <unistd.h>

namespace quadcrust::tools {

namespace {

using Clock = std::chrono::steady_clock;

class StderrProgress final : public ProgressSink {
public:
    StderrProgress() : mTty(::isatty(2) == 1) {}

    void begin(const std::string& phase, std::uint64_t total) override
    {
        std::lock_guard<std::mutex> lock(mMutex);
        mPhase = phase;
        mTotal = total;
        mDone = 0;
        mStart = Clock::now();
        mLast = mStart;
        mShown = false;
    }
    void update(std::uint64_t done) override
    {
        std::lock_guard<std::mutex> lock(mMutex);
        mDone = done;
        const auto now = Clock::now();
        const double age = seconds(mStart, now);
        if (age < 1.0) return;
        const double interval = mTty ? 0.1 : 5.0;
        if (mShown && seconds(mLast, now) < interval) return;
        mLast = now;
        mShown = true;
        draw(age, false);
    }
    void end() override
    {
        std::lock_guard<std::mutex> lock(mMutex);
        if (!mShown) return;
        mDone = mTotal;
        draw(seconds(mStart, Clock::now()), true);
        mShown = false;
    }

private:
    static double seconds(Clock::time_point a, Clock::time_point b)
    {
        return std::chrono::duration<double>(b - a).count();
    }
    void draw(double age, bool last)
    {
        const double frac = mTotal ? double(mDone) / double(mTotal) : 0.0;
        if (mTty) {
            constexpr int kWidth = 30;
            const int filled = mTotal ? int(frac * kWidth + 0.5) : 0;
            std::string bar(std::size_t(filled), '#');
            bar.resize(kWidth, mTotal ? '.' : ' ');
            std::fprintf(stderr, "\r\033[K%s [%s] %5.1f%%  %.1fs%s", mPhase.c_str(), bar.c_str(),
                         100 * frac, age, last ? "\n" : "");
        } else if (mTotal) {
            std::fprintf(stderr, "quadcrust: %s: %.0f%% (%.0fs)\n", mPhase.c_str(), 100 * frac, age);
        } else {
            std::fprintf(stderr, "quadcrust: %s: %.0fs\n", mPhase.c_str(), age);
        }
        std::fflush(stderr);
    }

    const bool mTty;
    std::mutex mMutex;
    std::string mPhase;
    std::uint64_t mTotal = 0;
    std::uint64_t mDone = 0;
    Clock::time_point mStart, mLast;
    bool mShown = false;
};

} // namespace

std::unique_ptr<ProgressSink> makeStderrProgress() { return std::make_unique<StderrProgress>(); }

} // namespace quadcrust::tools
