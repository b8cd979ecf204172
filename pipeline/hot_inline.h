// PENUMBRA_HOT_INLINE: forced inlining for the functions that run once per fragment.
#pragma once

// GCC and Clang otherwise keep depth_stencil_test, write_color and ColorTarget::store out of
// line in large draw loops (a call per fragment and target; bench/RESULTS.md). It
// also keeps prefetch-only helpers alive: GCC 12 deletes calls of an out-of-line function
// whose only effect is __builtin_prefetch.
#if defined(__GNUC__)
#define PENUMBRA_HOT_INLINE inline __attribute__((always_inline))
#else
#define PENUMBRA_HOT_INLINE inline
#endif
