/*
 * common — what every stage shares: logging through the caller's logger,
 * allocation through the caller's hooks, small numeric helpers.
 * No stage state lives here.
 */
#ifndef ILLUM_COMMON_H
#define ILLUM_COMMON_H

#include "illum/illum.h"

#include <stdarg.h>

#define ILLUM_ALIGN 64
#define ILLUM_PI 3.14159265358979323846

#if defined(__GNUC__)
#define ILLUM_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define ILLUM_PRINTF(a, b)
#endif

/* Formats one line and hands it to logger->fn; does nothing without one. */
void illum_log(const illum_logger *logger, illum_log_level level, const char *fmt, ...)
    ILLUM_PRINTF(3, 4);

/* 64-byte aligned memory through the hooks (or the C library). */
void *illum_alloc(const illum_allocator *a, size_t size);
void illum_free(const illum_allocator *a, void *ptr);

/* Grows *ptr (aligned, contents kept) to hold at least need elements of
 * size elem; *cap is the current capacity in elements. false when out of
 * memory (the old block is then kept). */
bool illum_grow(const illum_allocator *a, void **ptr, size_t *cap, size_t need, size_t elem);

static inline float clampf(float x, float lo, float hi) {
    return x < lo ? lo : (x > hi ? hi : x);
}

#endif
