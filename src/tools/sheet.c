/*
 * sheet — canvas, bitmap font, error colour map, legend and the contact
 * sheet's grid (sheet.h). Pure CPU drawing into 8-bit sRGB codes; the one
 * file format is PNG, through the library's own writer.
 */
#include "sheet.h"
#include "image.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_SIDE (1 << 15)

const uint8_t SHEET_MISMATCH[3] = {0, 230, 255};
const uint8_t SHEET_EMPTY[3] = {72, 72, 72};

illum_result sheet_canvas_init(sheet_canvas *c, int width, int height, const uint8_t bg[3]) {
    assert(c && bg);
    *c = (sheet_canvas){0};
    if (width < 1 || height < 1 || width > MAX_SIDE || height > MAX_SIDE)
        return ILLUM_INVALID_ARGUMENT;
    size_t n = (size_t)width * (size_t)height;
    c->rgb = malloc(n * 3);
    if (!c->rgb) return ILLUM_OUT_OF_MEMORY;
    c->width = width, c->height = height;
    for (size_t i = 0; i < n; i++) memcpy(c->rgb + 3 * i, bg, 3);
    return ILLUM_OK;
}

void sheet_canvas_free(sheet_canvas *c) {
    if (!c) return;
    free(c->rgb);
    *c = (sheet_canvas){0};
}

/* r clipped to the canvas; false when nothing is left. */
static bool clip(const sheet_canvas *c, sheet_rect *r) {
    long x0 = r->x, y0 = r->y, x1 = (long)r->x + r->w, y1 = (long)r->y + r->h;
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 > c->width) x1 = c->width;
    if (y1 > c->height) y1 = c->height;
    if (x0 >= x1 || y0 >= y1) return false;
    *r = (sheet_rect){(int)x0, (int)y0, (int)(x1 - x0), (int)(y1 - y0)};
    return true;
}

void sheet_fill(sheet_canvas *c, sheet_rect r, const uint8_t rgb[3]) {
    if (!clip(c, &r)) return;
    for (int y = r.y; y < r.y + r.h; y++)
        for (int x = r.x; x < r.x + r.w; x++)
            memcpy(c->rgb + 3 * ((size_t)y * (size_t)c->width + (size_t)x), rgb, 3);
}

static void put(sheet_canvas *c, int x, int y, const uint8_t rgb[3]) {
    if (x >= 0 && y >= 0 && x < c->width && y < c->height)
        memcpy(c->rgb + 3 * ((size_t)y * (size_t)c->width + (size_t)x), rgb, 3);
}

/* ---- Font ------------------------------------------------------------------
 * Seven rows a glyph, bit 4 the leftmost dot. */
typedef struct glyph {
    char ch;
    uint8_t rows[SHEET_GLYPH_H];
} glyph;

static const glyph FONT[] = {
    {' ', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}},
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
    {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
    {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
    {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
    {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
    {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}},
    {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
    {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}},
    {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}},
    {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}},
    {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}},
    {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}},
    {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}},
    {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}},
    {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}},
    {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}},
    {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}},
    {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}},
    {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},
    {';', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08}},
    {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}},
    {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
    {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}},
    {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
    {'^', {0x04, 0x0A, 0x11, 0x00, 0x00, 0x00, 0x00}},
    {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}},
    {'<', {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}},
    {'>', {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}},
    {'#', {0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A}},
    {'*', {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00}},
    {'\'', {0x04, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00}},
};

static const uint8_t UNKNOWN[SHEET_GLYPH_H] = {0x1F, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1F};

static const uint8_t *glyph_rows(char ch) {
    if (ch >= 'a' && ch <= 'z') ch = (char)(ch - 'a' + 'A');
    for (size_t i = 0; i < sizeof FONT / sizeof FONT[0]; i++)
        if (FONT[i].ch == ch) return FONT[i].rows;
    return UNKNOWN;
}

bool sheet_glyph_dot(char ch, int col, int row) {
    if (col < 0 || col >= SHEET_GLYPH_W || row < 0 || row >= SHEET_GLYPH_H) return false;
    return (glyph_rows(ch)[row] >> (SHEET_GLYPH_W - 1 - col)) & 1;
}

int sheet_text_width(const char *text, int scale) {
    size_t n = strlen(text);
    return n ? (int)(n * SHEET_ADVANCE - 1) * scale : 0;
}

int sheet_text(sheet_canvas *c, int x, int y, int scale, const char *text, const uint8_t rgb[3]) {
    assert(c && text && rgb);
    int pen = x;
    for (const char *p = text; *p; p++, pen += SHEET_ADVANCE * scale)
        for (int row = 0; row < SHEET_GLYPH_H; row++)
            for (int col = 0; col < SHEET_GLYPH_W; col++)
                if (sheet_glyph_dot(*p, col, row))
                    sheet_fill(c, (sheet_rect){pen + col * scale, y + row * scale, scale, scale}, rgb);
    return sheet_text_width(text, scale);
}

/* ---- Images ---------------------------------------------------------------- */

void sheet_blit_image(sheet_canvas *c, int x0, int y0, const illum_image *img, float ev) {
    assert(c && img);
    image_exposure ex;
    image_exposure_init(ev, true, &ex);
    image_srgb8_table t;
    image_srgb8_table_init(&t);
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++) {
            const float *px = img->rgba + 4 * ((size_t)y * (size_t)img->width + (size_t)x);
            uint8_t rgb[3];
            for (int k = 0; k < 3; k++) rgb[k] = image_srgb8_lookup(&t, image_expose(px[k], &ex));
            put(c, x0 + x, y0 + y, rgb);
        }
}

/* ---- Colour map -------------------------------------------------------------
 * Dark violet → magenta → orange → pale yellow, monotonic in lightness so
 * that a grey-scale print keeps the order; linear between the anchors. */
static const uint8_t RAMP[][3] = {
    {0, 0, 8}, {50, 16, 110}, {128, 36, 128}, {200, 58, 110},
    {245, 110, 80}, {252, 180, 110}, {252, 250, 190},
};
#define RAMP_N ((int)(sizeof RAMP / sizeof RAMP[0]))

void sheet_ramp(double t, uint8_t out[3]) {
    if (!(t > 0.0)) t = 0.0;
    if (t > 1.0) t = 1.0;
    double f = t * (RAMP_N - 1);
    int i = (int)f;
    if (i >= RAMP_N - 1) i = RAMP_N - 2;
    double u = f - i;
    for (int k = 0; k < 3; k++)
        out[k] = (uint8_t)lround(RAMP[i][k] + u * (RAMP[i + 1][k] - RAMP[i][k]));
}

void sheet_scale_for(double max, int stops, sheet_scale *out) {
    if (stops < 1) stops = 1;
    int hi = -20;
    if (max > 0.0 && isfinite(max)) hi = (int)ceil(log2(max));
    else if (max > 0.0) hi = 16; /* infinite errors: the top of anything finite that matters */
    if (hi > 16) hi = 16;
    if (hi < -40) hi = -40;
    *out = (sheet_scale){hi - stops, hi};
}

void sheet_error_colour(float e, const sheet_scale *s, uint8_t out[3]) {
    if (e == SHEET_ERR_MISMATCH) {
        memcpy(out, SHEET_MISMATCH, 3);
    } else if (e == SHEET_ERR_EMPTY) {
        memcpy(out, SHEET_EMPTY, 3);
    } else {
        double t = e > 0.0f ? (log2((double)e) - s->lo) / (s->hi - s->lo) : 0.0;
        sheet_ramp(isnan(t) ? 1.0 : t, out); /* NaN error: the top */
    }
}

void sheet_blit_errors(sheet_canvas *c, int x0, int y0, int w, int h, const float *err,
                       const sheet_scale *s) {
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint8_t rgb[3];
            sheet_error_colour(err[(size_t)y * (size_t)w + (size_t)x], s, rgb);
            put(c, x0 + x, y0 + y, rgb);
        }
}

static const uint8_t INK[3] = {235, 235, 235};

int sheet_legend_height(int scale) {
    /* bar, tick, label line, gap, the swatch line */
    return 12 * scale + 2 * scale + SHEET_LINE * scale + 2 * scale + SHEET_LINE * scale;
}

void sheet_legend(sheet_canvas *c, sheet_rect r, const sheet_scale *s, int scale) {
    char buf[64];
    int bar_h = 12 * scale;
    /* room for the widest label at each end */
    int margin = sheet_text_width("2^-20", scale) / 2 + scale;
    sheet_rect bar = {r.x + margin, r.y, r.w - 2 * margin, bar_h};
    if (bar.w < 2) return;
    for (int x = 0; x < bar.w; x++) {
        uint8_t rgb[3];
        sheet_ramp((double)x / (bar.w - 1), rgb);
        sheet_fill(c, (sheet_rect){bar.x + x, bar.y, 1, bar.h}, rgb);
    }
    /* label every k-th stop so that labels keep a glyph apart */
    int stops = s->hi - s->lo, every = 1;
    int label_w = sheet_text_width("2^-20", scale) + SHEET_ADVANCE * scale;
    while (every < stops && (double)bar.w / stops * every < label_w) every++;
    int ty = bar.y + bar.h;
    for (int k = s->lo; k <= s->hi; k++) {
        int x = bar.x + (int)lround((double)(k - s->lo) / stops * (bar.w - 1));
        sheet_fill(c, (sheet_rect){x, ty, scale, 2 * scale}, INK);
        if ((k - s->lo) % every && k != s->hi) continue;
        snprintf(buf, sizeof buf, "2^%d", k);
        int w = sheet_text_width(buf, scale);
        sheet_text(c, x - w / 2, ty + 3 * scale, scale, buf, INK);
    }
    int sy = ty + 3 * scale + SHEET_LINE * scale + 2 * scale, sx = bar.x;
    const char *text = "abs. error, max over RGB (log2 scale); at or below the left end incl. 0";
    sx += sheet_text(c, sx, sy, scale, text, INK) + 3 * SHEET_ADVANCE * scale;
    sheet_fill(c, (sheet_rect){sx, sy, SHEET_GLYPH_H * scale, SHEET_GLYPH_H * scale}, SHEET_MISMATCH);
    sx += (SHEET_GLYPH_H + 2) * scale;
    sx += sheet_text(c, sx, sy, scale, "covered in one image only", INK) + 3 * SHEET_ADVANCE * scale;
    sheet_fill(c, (sheet_rect){sx, sy, SHEET_GLYPH_H * scale, SHEET_GLYPH_H * scale}, SHEET_EMPTY);
    sx += (SHEET_GLYPH_H + 2) * scale;
    sheet_text(c, sx, sy, scale, "in neither", INK);
}

/* ---- Layout ------------------------------------------------------------------- */

illum_result sheet_layout_grid(int cols, int rows, int cell_w, int cell_h, int label_lines,
                               int scale, sheet_layout *out) {
    assert(out);
    memset(out, 0, sizeof *out);
    if (cols < 1 || rows < 1 || cols * rows > SHEET_MAX_CELLS || cell_w < 1 || cell_h < 1 ||
        label_lines < 0 || label_lines > 8 || scale < 1 || scale > 16)
        return ILLUM_INVALID_ARGUMENT;
    int m = 4 * scale;                              /* margin */
    int line = SHEET_LINE * scale;
    int label_h = label_lines * line;
    long width = (long)cols * cell_w + (long)(cols + 1) * m;
    long y = m;
    out->title = (sheet_rect){m, (int)y, (int)(width - 2 * m), line};
    y += line + m;
    for (int r = 0; r < rows; r++) {
        for (int c = 0; c < cols; c++) {
            int x = m + c * (cell_w + m), k = r * cols + c;
            out->label[k] = (sheet_rect){x, (int)y, cell_w, label_h};
            out->cell[k] = (sheet_rect){x, (int)(y + label_h), cell_w, cell_h};
        }
        y += label_h + cell_h + m;
    }
    out->legend = (sheet_rect){m, (int)y, (int)(width - 2 * m), sheet_legend_height(scale)};
    y += out->legend.h + m;
    if (width > MAX_SIDE || y > MAX_SIDE) return ILLUM_INVALID_ARGUMENT;
    out->width = (int)width, out->height = (int)y;
    out->cols = cols, out->rows = rows, out->scale = scale;
    return ILLUM_OK;
}

/* ---- Output ------------------------------------------------------------------- */

double sheet_srgb8_to_linear(uint8_t k) {
    double v = k / 255.0;
    return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
}

illum_result sheet_write_png(const sheet_canvas *c, const char *path, const illum_logger *logger) {
    assert(c && path); /* logger may be NULL */
    size_t n = (size_t)c->width * (size_t)c->height;
    float *rgba = malloc(n * 4 * sizeof(float));
    if (!rgba) {
        illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: out of memory", path);
        return ILLUM_OUT_OF_MEMORY;
    }
    float lin[256];
    for (int k = 0; k < 256; k++) lin[k] = (float)sheet_srgb8_to_linear((uint8_t)k);
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++) rgba[4 * i + (size_t)k] = lin[c->rgb[3 * i + (size_t)k]];
        rgba[4 * i + 3] = 1.0f;
    }
    illum_image img = {.width = c->width, .height = c->height, .rgba = rgba};
    illum_output_options opt = {.logger = logger ? *logger : (illum_logger){0}};
    illum_result r = illum_image_write_png(&img, path, &opt);
    free(rgba);
    return r;
}
