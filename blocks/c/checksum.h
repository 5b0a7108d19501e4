/* The checksum of a serialized FMU state (FNV-1a, 64 bits): bytes altered on their way back are refused. Shared by
   the C FMUs (wec_core.c) and the guard of the Python FMUs (guard/state_guard.c). */
#ifndef CHECKSUM_H
#define CHECKSUM_H

#include <stddef.h>
#include <stdint.h>

static inline uint64_t fnv1a(const void *data, size_t n) {
    const unsigned char *p = (const unsigned char *)data;
    uint64_t h = 1469598103934665603ULL;
    for (size_t k = 0; k < n; k++) h = (h ^ p[k]) * 1099511628211ULL;
    return h;
}

#endif
