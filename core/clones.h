// AVX2 and default clones of hot loops, chosen at load time by an ifunc resolver. The resolver
// runs before the sanitizers' runtimes start, so sanitized builds use one version.
#pragma once

#if defined(SDSLAM_SANITIZED)
#define SDSLAM_CLONES
#else
#define SDSLAM_CLONES __attribute__((target_clones("avx2", "default")))
#endif
