/*
 * common — what every stage shares: logging through the caller's logger,
 * allocation through the caller's hooks, small numeric helpers.
 * No stage state lives here.
 */
#ifndef ILLUM_COMMON_H
#define ILLUM_COMMON_H

#include "illum/illum.h"

#include <stdarg.h>

/* The features an embedded build can leave out (include/illum/illum.h,
 * "Build options"): 1 when built in. What is left out is ILLUM_UNSUPPORTED
 * when asked for, and its code is dead (these are constants). The third,
 * ILLUM_NO_MESSAGES, is below at illum_log. */
#ifdef ILLUM_NO_TEXTURES
#define ILLUM_WITH_TEXTURES 0
#else
#define ILLUM_WITH_TEXTURES 1
#endif
#ifdef ILLUM_NO_REFERENCE
#define ILLUM_WITH_REFERENCE 0
#else
#define ILLUM_WITH_REFERENCE 1
#endif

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
#ifdef ILLUM_NO_MESSAGES
/* No text: the calls vanish, arguments unevaluated (only sizeof sees them,
 * so the format is still checked); illum_log_format is never defined. */
int illum_log_format(const char *fmt, ...) ILLUM_PRINTF(1, 2);
#define illum_log(logger, level, ...) \
    ((void)(logger), (void)(level), (void)sizeof(illum_log_format(__VA_ARGS__)))
/* A name that is only ever printed (a memory block's, render.h): "". */
#define ILLUM_TEXT(s) ""
#else
#define ILLUM_TEXT(s) s
#endif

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
