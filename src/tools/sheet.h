/*
 * sheet — pictures made of pictures (issue 6): an 8-bit sRGB canvas with
 * filled rectangles, a built-in 5 × 7 bitmap font, rendered images
 * blitted as their PNG preview would show them, an error colour map with
 * its legend, the grid layout of the contact sheet of `illum modes`, and
 * the PNG write (through illum_image_write_png, so the temporary-file
 * rule holds).
 *
 * in:  sizes, text, illum_image, per-pixel error maps (compare.h)
 * out: canvas pixels (row 0 at the top, 3 bytes a pixel, sRGB codes)
 *
 * Invariants: every drawing call clips to the canvas, so no rectangle or
 * text can write outside it; the layout is pure arithmetic (tested
 * without drawing) and its rectangles never overlap.
 */
#ifndef ILLUM_SHEET_H
#define ILLUM_SHEET_H

#include "common.h"

#include <stdint.h>

typedef struct sheet_canvas {
    int width, height;
    uint8_t *rgb; /* width · height · 3 */
} sheet_canvas;

typedef struct sheet_rect {
    int x, y, w, h;
} sheet_rect;

/* ILLUM_INVALID_ARGUMENT (size < 1 or above 2^15), ILLUM_OUT_OF_MEMORY. */
illum_result sheet_canvas_init(sheet_canvas *c, int width, int height, const uint8_t bg[3]);
void sheet_canvas_free(sheet_canvas *c); /* accepts NULL */

void sheet_fill(sheet_canvas *c, sheet_rect r, const uint8_t rgb[3]);

/* ---- Text ----------------------------------------------------------------
 * Glyphs of 5 × 7 dots in a 6 × 9 cell, each dot `scale` pixels square:
 * digits, A–Z (lower case is drawn as upper case), space and
 * . , - + : = ( ) / % ^ _ < > # * ' ; anything else is a hollow box. */
#define SHEET_GLYPH_W 5
#define SHEET_GLYPH_H 7
#define SHEET_ADVANCE 6 /* dots from one glyph to the next */
#define SHEET_LINE 9    /* dots from one line to the next */

/* Whether dot (col, row) of ch's glyph is set (row 0 at the top). */
bool sheet_glyph_dot(char ch, int col, int row);
int sheet_text_width(const char *text, int scale);
/* Draws text with its top-left corner at (x, y); returns its width. */
int sheet_text(sheet_canvas *c, int x, int y, int scale, const char *text, const uint8_t rgb[3]);

/* ---- Images --------------------------------------------------------------- */

/* The image at (x, y) as the PNG preview shows it: RGB × 2^ev, clamped,
 * sRGB-encoded (image.h's exact codes). */
void sheet_blit_image(sheet_canvas *c, int x, int y, const illum_image *image, float ev);

/* ---- Error colour map ------------------------------------------------------
 * A log2 scale from 2^lo (and below, and 0) to 2^hi (and above) through a
 * dark-to-bright ramp; two colours outside the ramp mark the pixels covered
 * in one image only and those covered in neither. */
typedef struct sheet_scale {
    int lo, hi; /* log2 of the ends, lo < hi */
} sheet_scale;

extern const uint8_t SHEET_MISMATCH[3]; /* covered in one image only */
extern const uint8_t SHEET_EMPTY[3];    /* covered in neither */

/* The scale for errors up to max: hi = ceil(log2 max) (at least lo + 1),
 * lo = hi − stops. */
void sheet_scale_for(double max, int stops, sheet_scale *out);
/* Colour of the ramp at t in [0, 1] (clamped). */
void sheet_ramp(double t, uint8_t out[3]);
/* Colour of one error value: e ≥ 0 on the ramp, SHEET_ERR_MISMATCH or
 * SHEET_ERR_EMPTY. */
#define SHEET_ERR_MISMATCH (-1.0f)
#define SHEET_ERR_EMPTY (-2.0f)
void sheet_error_colour(float e, const sheet_scale *s, uint8_t out[3]);

/* An error map (width · height values, as compare_error_map makes) at (x, y). */
void sheet_blit_errors(sheet_canvas *c, int x, int y, int width, int height, const float *err,
                       const sheet_scale *s);

/* The legend in r: the ramp as a bar with a tick and a "2^k" label at
 * every stop that fits, then the two special colours with their names. */
void sheet_legend(sheet_canvas *c, sheet_rect r, const sheet_scale *s, int scale);
/* Height the legend needs at a text scale. */
int sheet_legend_height(int scale);

/* ---- The contact sheet's grid ---------------------------------------------
 * A title line, then rows of cells, each under a label line, then the
 * legend; margins between everything. */
#define SHEET_MAX_CELLS 32

typedef struct sheet_layout {
    int width, height;     /* of the whole sheet */
    int cols, rows, scale;
    sheet_rect title;
    sheet_rect label[SHEET_MAX_CELLS]; /* row-major: row · cols + col */
    sheet_rect cell[SHEET_MAX_CELLS];
    sheet_rect legend;
} sheet_layout;

/* ILLUM_INVALID_ARGUMENT for cols · rows outside 1 … SHEET_MAX_CELLS, a
 * cell size < 1 or a sheet beyond 2^15 a side. label_lines: text lines
 * above each cell. */
illum_result sheet_layout_grid(int cols, int rows, int cell_w, int cell_h, int label_lines,
                               int scale, sheet_layout *out);

/* ---- Output --------------------------------------------------------------- */

/* The canvas as an 8-bit sRGB PNG (exactly these codes), through
 * illum_image_write_png: temporary file and rename. */
illum_result sheet_write_png(const sheet_canvas *c, const char *path, const illum_logger *logger);

/* The linear value whose sRGB code is k (the inverse transfer function,
 * in double); image_linear_to_srgb8 maps it back to k. */
double sheet_srgb8_to_linear(uint8_t k);

#endif
