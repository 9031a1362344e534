/*
 * common — result strings, logging and allocation shared by every stage.
 */
#include "common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *illum_result_str(illum_result result) {
    static const char *const messages[] = {
#define ILLUM_X(name, msg) msg,
        ILLUM_RESULT_LIST(ILLUM_X)
#undef ILLUM_X
    };
    if ((unsigned)result >= ILLUM_RESULT_COUNT) return "unknown result";
    return messages[result];
}

#ifndef ILLUM_NO_MESSAGES
void illum_log(const illum_logger *logger, illum_log_level level, const char *fmt, ...) {
    if (!logger || !logger->fn) return;
    char line[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    logger->fn(logger->user, level, line);
}
#endif

void *illum_alloc(const illum_allocator *a, size_t size) {
    if (size == 0) size = 1;
    if (a && a->alloc) return a->alloc(a->user, size);
    size_t rounded = (size + ILLUM_ALIGN - 1) / ILLUM_ALIGN * ILLUM_ALIGN;
    if (rounded < size) return NULL;
    return aligned_alloc(ILLUM_ALIGN, rounded);
}

void illum_free(const illum_allocator *a, void *ptr) {
    if (!ptr) return;
    if (a && a->free) a->free(a->user, ptr);
    else free(ptr);
}

bool illum_grow(const illum_allocator *a, void **ptr, size_t *cap, size_t need, size_t elem) {
    if (need <= *cap) return true;
    size_t n = *cap ? *cap : 64;
    while (n < need) {
        if (n > SIZE_MAX / 2) return false;
        n *= 2;
    }
    if (n > SIZE_MAX / elem) return false;
    void *p = illum_alloc(a, n * elem);
    if (!p) return false;
    if (*ptr) {
        memcpy(p, *ptr, *cap * elem);
        illum_free(a, *ptr);
    }
    *ptr = p;
    *cap = n;
    return true;
}
