// Internal to core (not installed): how the extractor's whole-image pixel loops are compiled.
// Each loop marked ASTRODECK_PIXEL_LOOP is built twice, for AVX2 and for the x86-64
// baseline, and the dynamic loader picks one for the CPU it runs on (GCC's target_clones:
// one binary for every ship computer). AVX2 without FMA changes only the vector width, not
// the arithmetic (no fused multiply-adds, the same lane order in every sum), so both clones
// give bit-identical results. On a whole frame the AVX2 clones save about a sixth.
// Sanitizer builds and other compilers get the plain function.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define ASTRODECK_PIXEL_LOOP __attribute__((target_clones("avx2", "default")))
#else
#define ASTRODECK_PIXEL_LOOP
#endif

// A small function a pixel loop calls per element: inlined, so the loop stays one vectorisable
// body.
#if defined(__GNUC__)
#define ASTRODECK_INLINE inline __attribute__((always_inline))
#else
#define ASTRODECK_INLINE inline
#endif
