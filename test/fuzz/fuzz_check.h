// FUZZ_CHECK(cond): an invariant a harness asserts on every input. Unlike
// assert() it stays on in the fuzz build (NDEBUG), and it names the failed
// condition before aborting so the crash report says which one.
#pragma once

#include <cstdio>
#include <cstdlib>

#define FUZZ_CHECK(condition)                                      \
  do {                                                             \
    if (!(condition)) {                                            \
      std::fprintf(stderr, "FUZZ_CHECK failed: %s\n", #condition); \
      std::abort();                                                \
    }                                                              \
  } while (0)
