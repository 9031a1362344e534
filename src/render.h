/*
 * render — the frame (render.c). What tests and tools may look at beyond
 * the public API.
 */
#ifndef ILLUM_RENDER_H
#define ILLUM_RENDER_H

#include "setup.h"

/* Keep each pixel's record id as raster left it (before resolve) from the
 * next frame on; render_ids() returns them (NULL before). ILLUM_UNSUPPORTED
 * in the small build (ILLUM_SMALL). */
illum_result render_keep_ids(illum_renderer *r);
const uint32_t *render_ids(const illum_renderer *r);

/* Streaming stores for the colour plane on or off (where there are any,
 * fb.h), whatever its size: to test that they change no pixel. */
void render_set_stream(illum_renderer *r, bool on);

/* Flush (raster and resolve) when this many records are pending after a
 * setup job of job_chunks chunks, instead of FLUSH_RECORDS and JOB_CHUNKS:
 * to test that flushing changes no pixel. */
void render_set_flush(illum_renderer *r, size_t records, size_t job_chunks);

/* The records of the last flush of the last frame (worker by worker, not
 * in draw order), and one by its id. */
size_t render_record_count(const illum_renderer *r);
const tri *render_record(const illum_renderer *r, size_t k);
const tri *render_record_by_id(const illum_renderer *r, uint32_t id);

/* The memory plan (render_frame.h) of desc and scene, block by block: what
 * a fresh renderer holds after create and reserve(scene), one entry an
 * allocation (any order). Returns the number of blocks; writes at most cap.
 * 0 for an invalid desc. */
typedef struct render_block {
    const char *name; /* "" in a build with ILLUM_NO_MESSAGES */
    size_t bytes;
} render_block;
size_t render_plan_blocks(const illum_renderer_desc *desc, const illum_scene *scene,
                          render_block *out, size_t cap);

#endif
