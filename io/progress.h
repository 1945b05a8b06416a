// SPDX-License-Identifier: MPL-2.0
/// @file progress.h
/// @brief Progress and cancellation hook passed to long-running operations (defaults to none).
#pragma once

#include <cstdint>
#include <string>

namespace quadcrust {

/// @brief Receives progress from long operations. Implementations are called per batch
/// (a few thousand elements or one leaf node), never per element; they must be cheap.
class ProgressSink {
public:
    virtual ~ProgressSink() = default;
    /// @brief A new phase starts; @p total is the amount of work in arbitrary units (0 = unknown).
    virtual void begin(const std::string& phase, std::uint64_t total) = 0;
    /// @brief @p done units of the current phase are finished (monotone).
    virtual void update(std::uint64_t done) = 0;
    /// @brief The current phase is finished.
    virtual void end() = 0;
};

namespace detail {

/// @brief RAII phase on an optional sink; every call is a no-op when the sink is null.
class ProgressPhase {
public:
    ProgressPhase(ProgressSink* sink, const std::string& phase, std::uint64_t total)
        : mSink(sink)
    {
        if (mSink) mSink->begin(phase, total);
    }
    ~ProgressPhase()
    {
        if (mSink) mSink->end();
    }
    ProgressPhase(const ProgressPhase&) = delete;
    ProgressPhase& operator=(const ProgressPhase&) = delete;
    void update(std::uint64_t done)
    {
        if (mSink) mSink->update(done);
    }

private:
    ProgressSink* mSink;
};

} // namespace detail
} // namespace quadcrust
