// SPDX-License-Identifier: MPL-2.0
/// @file progress_bar.h
/// @brief Progress on stderr: a redrawn bar on a terminal, plain periodic lines otherwise.
#pragma once

#include "io/progress.h"

#include <memory>

namespace quadcrust::tools {

/// @brief Shows a phase only once it has run for about a second, then redraws at most 10×/s
/// (terminal) or prints a line every 5 s (pipes, logs). Thread-safe.
std::unique_ptr<ProgressSink> makeStderrProgress();

} // namespace quadcrust::tools
