#pragma once
// What a fuzz target asserts beyond "no crash, no sanitizer report, no uncaught exception":
// a property of the code under test that broke stops the run like a crash does, with the
// property named on stderr, so libFuzzer saves the input (tests/fuzz/README.md).
#include <cstdio>
#include <cstdlib>

#define SHOAL_FUZZ_CHECK(condition, what)                                             \
  do {                                                                                \
    if (!(condition)) {                                                               \
      std::fprintf(stderr, "shoal fuzz: property broken: %s (%s:%d)\n", (what),       \
                   __FILE__, __LINE__);                                               \
      std::abort();                                                                   \
    }                                                                                 \
  } while (false)
