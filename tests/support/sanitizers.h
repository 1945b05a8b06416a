// SPDX-License-Identifier: MPL-2.0
/// @file sanitizers.h
/// @brief Whether the tests were built with AddressSanitizer (`make sanitize`), for the few
/// checks that measure the CLI's resident set: ASan's shadow memory, redzones and quarantine
/// make it several times larger, so a `--memory-budget` the plain build meets is not met there.
#pragma once

namespace quadcrust::test {

/// @brief True when built with AddressSanitizer (GCC's macro, or clang's feature test).
constexpr bool kAddressSanitizer =
#if defined(__SANITIZE_ADDRESS__)
    true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
    true;
#else
    false;
#endif
#else
    false;
#endif

} // namespace quadcrust::test
