#pragma once
// The exit codes of every shoal process and diagnostic (issue 13, item 6).

namespace shoal {

// bad options, a bad scenario or refused input: one line on stderr, nothing started
inline constexpr int kExitInvalidInput = 2;
// the run or the work failed (logged)
inline constexpr int kExitRuntimeFailure = 1;

}  // namespace shoal
