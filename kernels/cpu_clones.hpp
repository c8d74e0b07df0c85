#pragma once
// DUALMAP_CPU_CLONES: compile a function once per instruction set (AVX-512 as x86-64-v4, AVX2,
// the default), the clone picked at load time (ifunc). For the CPU loops GCC vectorizes
// (kernels/mesh_rows.cpp, kernels/octree_keys.cpp): their results do not depend on the clone,
// as they use only integer and correctly rounded IEEE operations (add, mul, div, sqrt; no FMA
// under -ffp-contract=off).
// Empty under a sanitizer: the ifunc resolver runs during relocation, before the sanitizer's
// runtime is set up, and its instrumented entry crashes there (seen with clang 14 TSan).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define DUALMAP_CPU_CLONES
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer) || __has_feature(address_sanitizer)
#define DUALMAP_CPU_CLONES
#endif
#endif
#ifndef DUALMAP_CPU_CLONES
#define DUALMAP_CPU_CLONES [[gnu::target_clones("arch=x86-64-v4", "avx2", "default")]]
#endif
