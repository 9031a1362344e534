/*
 * image — output stage, the part without a file-format library
 * (SHADING.md §7): argument checks, the per-pixel transform, float ↔ half,
 * the sRGB encoding, the automatic exposure and the temporary-file-then-
 * rename helper that exr.c and png.c write through.
 *
 * in:  illum_image (linear RGBA float, row 0 at the top, optional Z)
 * out: exposed pixel values and the bytes of complete files
 *
 * Invariants: no global state; no allocation but the selection buffer of
 * the auto exposure (which has an allocation-free fallback) and the name
 * of the temporary file.
 */
#include "image.h"

#include <assert.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* ---- Argument checks --------------------------------------------------- */

illum_result image_check_stream_args(const char *path, int width, int height,
                                     const illum_output_options *options, const char *format) {
    const illum_logger *logger = options ? &options->logger : NULL;
    assert(path);
    const char *name = path;
    if (!path[0]) {
        illum_log(logger, ILLUM_LOG_ERROR, "%s writer: no file name given", format);
        return ILLUM_INVALID_ARGUMENT;
    }
    /* 16384 × 16384 is the renderer's limit; the byte counts of the
     * writers (width · height · 5 channels · 4 bytes) must fit size_t and
     * EXR's int32 coordinates. */
    if (width <= 0 || height <= 0 || width > (1 << 24) || height > (1 << 24) ||
        (size_t)width > SIZE_MAX / 20 / (size_t)height) {
        illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: image size %d x %d out of range",
                  name, width, height);
        return ILLUM_INVALID_ARGUMENT;
    }
    if (options && !isfinite(options->exposure)) {
        illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: exposure %g is not finite", name,
                  (double)options->exposure);
        return ILLUM_INVALID_ARGUMENT;
    }
    if (options && (unsigned)options->compression >= ILLUM_COMPRESSION_COUNT) {
        illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: compression %d out of range", name,
                  (int)options->compression);
        return ILLUM_INVALID_ARGUMENT;
    }
    if (options && (options->zip_level < 0 || options->zip_level > 9)) {
        illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: zip_level %d out of range 0 … 9",
                  name, options->zip_level);
        return ILLUM_INVALID_ARGUMENT;
    }
    if (options && (options->threads < 0 || options->threads > 32)) {
        illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: threads %d out of range 0 … 32",
                  name, options->threads);
        return ILLUM_INVALID_ARGUMENT;
    }
    return ILLUM_OK;
}

illum_result image_check_write_args(const illum_image *image, const char *path,
                                    const illum_output_options *options, const char *format) {
    const illum_logger *logger = options ? &options->logger : NULL;
    assert(image && path);
    const char *name = path;
    illum_result r = image_check_stream_args(path, image->width, image->height, options, format);
    if (r != ILLUM_OK) return r;
    if (!image->rgba) {
        illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: the image has no pixels", name);
        return ILLUM_INVALID_ARGUMENT;
    }
    if (options && options->depth && !image->depth) {
        illum_log(logger, ILLUM_LOG_ERROR,
                  "cannot write %s: a Z channel was asked for but the image has no depth",
                  name);
        return ILLUM_INVALID_ARGUMENT;
    }
    return ILLUM_OK;
}

void image_fail(image_failure *f, illum_result result, const char *fmt, ...) {
    if (f->result != ILLUM_OK) return;
    f->result = result;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(f->message, sizeof f->message, fmt, ap);
    va_end(ap);
}

const char *image_band_problem(const illum_image *band, int y0, int y1, int width, int height,
                               bool depth) {
    if (y0 < 0 || y1 > height || y0 >= y1) return "band rows out of range";
    if (band->width != width || band->height != y1 - y0) return "band size does not match";
    if (!band->rgba) return "band without pixels";
    if (depth && !band->depth) return "band without depth (Z was asked for)";
    return NULL;
}

/* ---- The per-pixel transform -------------------------------------------- */

void image_exposure_init(float ev, bool clamp, image_exposure *out) {
    /* Beyond ±300 every float × 2^EV is already 0 or ±inf (floats span
     * 2^-149 … 2^128), and 2^±300 is still a finite double, so 0 stays 0. */
    double e = isfinite(ev) ? (double)ev : 0.0;
    if (e > 300.0) e = 300.0;
    if (e < -300.0) e = -300.0;
    out->scale = exp2(e);
    out->clamp = clamp;
}

/* ---- Number formats ------------------------------------------------------ */

static float bits_float(uint32_t u) {
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

uint16_t image_double_to_half(double d) {
    uint64_t x;
    memcpy(&x, &d, sizeof x);
    uint16_t sign = (uint16_t)((x >> 48) & 0x8000u);
    uint64_t ax = x & 0x7fffffffffffffffu;

    if (ax >= 0x7ff0000000000000u) {
        if (ax == 0x7ff0000000000000u) return (uint16_t)(sign | 0x7c00u);
        /* NaN: quiet bit set so that no payload truncates to infinity. */
        return (uint16_t)(sign | 0x7e00u | ((ax >> 42) & 0x3ffu));
    }
    /* 65520 = 65504 + half an ulp: the tie goes to the even neighbour,
     * which is 2^16, beyond the largest half: infinity. */
    if (ax >= 0x40effe0000000000u) return (uint16_t)(sign | 0x7c00u);

    if (ax >= 0x3f10000000000000u) {
        /* Normal half (|d| ≥ 2^-14): rebias the exponent (1023 → 15),
         * keep 10 of the 52 fraction bits, round on the other 42. */
        uint64_t h = ((ax >> 52) - 1008u) << 10 | ((ax >> 42) & 0x3ffu);
        uint64_t rest = ax & 0x3ffffffffffu;
        uint64_t halfway = (uint64_t)1 << 41;
        if (rest > halfway || (rest == halfway && (h & 1u))) h++; /* may carry into the exponent: right */
        return (uint16_t)(sign | h);
    }
    /* |d| ≤ 2^-25 rounds to ±0 (2^-25 itself is the tie, 0 the even side);
     * this takes the double subnormals too. */
    if (ax <= 0x3e60000000000000u) return sign;

    /* Subnormal half: m · 2^-24 with m = round(|d| · 2^24). |d| = M · 2^(E−1075)
     * (M with its implicit bit), so m = M · 2^(E−1051), a right shift by
     * 1051 − E ∈ [43, 53] here. */
    uint64_t e = ax >> 52;
    uint64_t mant = (ax & 0xfffffffffffffu) | 0x10000000000000u;
    unsigned shift = (unsigned)(1051u - e);
    uint64_t m = mant >> shift;
    uint64_t rest = mant & (((uint64_t)1 << shift) - 1u);
    uint64_t halfway = (uint64_t)1 << (shift - 1u);
    if (rest > halfway || (rest == halfway && (m & 1u))) m++; /* 0x400 is the smallest normal: right */
    return (uint16_t)(sign | m);
}

float image_half_to_float(uint16_t h) {
    uint32_t sign = (uint32_t)(h & 0x8000u) << 16;
    uint32_t e = (h >> 10) & 0x1fu;
    uint32_t m = h & 0x3ffu;
    if (e == 0x1fu) return bits_float(sign | 0x7f800000u | (m << 13));
    if (e != 0) return bits_float(sign | ((e + 112u) << 23) | (m << 13));
    if (m == 0) return bits_float(sign);
    /* Subnormal: m · 2^-24 is exact in float. */
    float v = (float)m * 0x1p-24f;
    return sign ? -v : v;
}

uint8_t image_linear_to_srgb8(double x) {
    if (!(x > 0.0)) return 0; /* also NaN */
    if (x >= 1.0) return 255;
    double s = x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
    /* round(): to nearest, halves away from zero, without the extra
     * rounding that floor(x + 0.5) can add. s ∈ [0, 1] here. */
    double code = round(s * 255.0);
    if (code < 0.0) code = 0.0;
    if (code > 255.0) code = 255.0;
    return (uint8_t)code;
}

static double bits_double(uint64_t u) {
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

void image_srgb8_table_init(image_srgb8_table *table) {
    table->t[0] = 0.0;
    for (unsigned k = 1; k < 256; k++) {
        /* Smallest positive double bits b ≤ bits(1.0) with code(b) ≥ k; the
         * code of 1.0 is 255, so one exists. Positive doubles order as
         * their bits. */
        uint64_t lo = 1, hi = 0x3ff0000000000000u;
        while (lo < hi) {
            uint64_t mid = lo + (hi - lo) / 2;
            if (image_linear_to_srgb8(bits_double(mid)) >= k) hi = mid;
            else lo = mid + 1;
        }
        table->t[k] = bits_double(lo);
    }
}

/* ---- Auto exposure ------------------------------------------------------- */

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void swap_d(double *a, double *b) {
    double t = *a;
    *a = *b;
    *b = t;
}

double image_select(double *v, size_t n, size_t k) {
    size_t lo = 0, hi = n; /* the answer is in v[lo … hi−1] */
    /* Each round should shrink the range to ≤ 3/4 most of the time; the
     * budget allows 2·log2(n) + 8 rounds before falling back to a sort. */
    unsigned budget = 8;
    for (size_t m = n; m > 1; m >>= 1) budget += 2;

    while (hi - lo > 16) {
        if (budget-- == 0) {
            qsort(v + lo, hi - lo, sizeof *v, cmp_double);
            return v[k];
        }
        /* Median of three (first, middle, last) as the pivot. */
        size_t mid = lo + (hi - lo) / 2;
        double a = v[lo], b = v[mid], c = v[hi - 1];
        double pivot = a < b ? (b < c ? b : (a < c ? c : a)) : (a < c ? a : (b < c ? c : b));

        /* Three-way partition (Dijkstra): [lo, lt) < pivot, [lt, i) = pivot,
         * [gt, hi) > pivot. */
        size_t lt = lo, i = lo, gt = hi;
        while (i < gt) {
            if (v[i] < pivot) swap_d(&v[lt++], &v[i++]);
            else if (v[i] > pivot) swap_d(&v[i], &v[--gt]);
            else i++;
        }
        if (k < lt) hi = lt;
        else if (k >= gt) lo = gt;
        else return pivot;
    }
    /* Insertion sort of the last few. */
    for (size_t i = lo + 1; i < hi; i++) {
        double x = v[i];
        size_t j = i;
        while (j > lo && v[j - 1] > x) {
            v[j] = v[j - 1];
            j--;
        }
        v[j] = x;
    }
    return v[k];
}

/* A key whose unsigned order is the numeric order of non-NaN doubles
 * (−0 just below +0, which the selection sees as equal; harmless: both
 * give Y₉₉ ≤ 0). */
static uint64_t order_key(double d) {
    uint64_t u;
    memcpy(&u, &d, sizeof u);
    return (u >> 63) ? ~u : (u | 0x8000000000000000u);
}

static double key_double(uint64_t key) {
    uint64_t u = (key >> 63) ? (key & 0x7fffffffffffffffu) : ~key;
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

/* A covered pixel's luminance; a NaN luminance counts as 0 (as glpeer
 * does: the pixel is covered, its colour just has no order). */
static bool covered_luminance(const float *px, double *y) {
    if (!(px[3] > 0.0f)) return false;
    *y = image_luminance(px);
    if (isnan(*y)) *y = 0.0;
    return true;
}

double image_select_luminance_bisect(const illum_image *image, size_t k) {
    size_t count = (size_t)image->width * (size_t)image->height;
    /* Smallest key K with #{Y : key(Y) ≤ K} ≥ k + 1; it is the key of an
     * actual Y, since the count only steps at such keys. */
    uint64_t lo = 0, hi = UINT64_MAX;
    while (lo < hi) {
        uint64_t mid = lo + (hi - lo) / 2;
        size_t below = 0;
        for (size_t i = 0; i < count; i++) {
            double y;
            if (covered_luminance(image->rgba + 4 * i, &y) && order_key(y) <= mid) below++;
        }
        if (below >= k + 1) hi = mid;
        else lo = mid + 1;
    }
    return key_double(lo);
}

float illum_image_auto_exposure(const illum_image *image) {
    assert(image);
    if (!image->rgba || image->width <= 0 || image->height <= 0) return 0.0f;
    size_t count = (size_t)image->width * (size_t)image->height;

    double *y = count <= SIZE_MAX / sizeof *y ? malloc(count * sizeof *y) : NULL;
    size_t n = 0;
    if (y) {
        for (size_t i = 0; i < count; i++)
            if (covered_luminance(image->rgba + 4 * i, &y[n])) n++;
    } else {
        double unused;
        for (size_t i = 0; i < count; i++)
            if (covered_luminance(image->rgba + 4 * i, &unused)) n++;
    }
    if (n == 0) {
        free(y);
        return 0.0f;
    }
    /* Nearest rank: the ⌈0.99 n⌉-th smallest, in integers (0.99 has no
     * exact binary form, so ceil(0.99 * n) can be off by one):
     * ⌈n − n/100⌉ = n − ⌊n/100⌋, which cannot overflow and is ≥ 1. */
    size_t rank = n - n / 100;
    double y99 = y ? image_select(y, n, rank - 1) : image_select_luminance_bisect(image, rank - 1);
    free(y);
    /* Y₉₉ = +inf would give EV = −inf and a black (or NaN) image: no
     * exposure is the more useful answer, as for Y₉₉ ≤ 0. */
    if (!(y99 > 0.0) || isinf(y99)) return 0.0f;
    return (float)-log2(y99);
}

/* ---- Files that appear complete or not at all --------------------------- */

void image_log_write_error(const illum_logger *logger, const char *path, int errnum,
                           const char *detail) {
    char buf[256];
    const char *problem = detail ? detail : "write failed";
    if (errnum != 0) {
        if (strerror_r(errnum, buf, sizeof buf) == 0) problem = buf;
        else {
            snprintf(buf, sizeof buf, "error %d", errnum);
            problem = buf;
        }
    }
    illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: %s", path, problem);
}

/* splitmix64: enough to make the temporary names unlikely to collide;
 * O_EXCL makes a collision harmless (another name is tried). */
static uint64_t mix64(uint64_t z) {
    z += 0x9e3779b97f4a7c15u;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

illum_result image_file_create(const char *path, const illum_logger *logger, image_file *f) {
    *f = (image_file){.path = path, .fd = -1};

    struct stat st;
    if (stat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode)) {
            image_log_write_error(logger, path, EISDIR, NULL);
            return ILLUM_IO_ERROR;
        }
        if (!S_ISREG(st.st_mode)) {
            image_log_write_error(logger, path, 0, "exists and is not a regular file");
            return ILLUM_IO_ERROR;
        }
    }

    static const char suffix[] = ".tmp";
    static const char alphabet[] = "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ";
    size_t len = strlen(path);
    char *tmp = malloc(len + sizeof suffix + 6);
    if (!tmp) {
        illum_log(logger, ILLUM_LOG_ERROR, "cannot write %s: out of memory", path);
        return ILLUM_OUT_OF_MEMORY;
    }
    memcpy(tmp, path, len);
    memcpy(tmp + len, suffix, sizeof suffix - 1);
    char *x = tmp + len + sizeof suffix - 1;
    x[6] = '\0';

    struct timespec ts = {0, 0};
    clock_gettime(CLOCK_REALTIME, &ts);
    uint64_t seed = (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
    seed ^= (uint64_t)getpid() << 32;
    seed ^= (uint64_t)(uintptr_t)&st; /* differs between threads */

    int fd = -1, err = 0;
    for (int attempt = 0; attempt < 100 && fd < 0; attempt++) {
        uint64_t r = mix64(seed + (uint64_t)attempt);
        for (int i = 0; i < 6; i++) {
            x[i] = alphabet[r % 62];
            r /= 62;
        }
        fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        err = fd < 0 ? errno : 0;
        if (fd < 0 && err != EEXIST && err != EINTR) break;
    }
    if (fd < 0) {
        image_log_write_error(logger, path, err, NULL);
        free(tmp);
        return ILLUM_IO_ERROR;
    }
    f->tmp_path = tmp;
    f->fd = fd;
    return ILLUM_OK;
}

bool image_file_pwrite(image_file *f, const void *data, size_t size, uint64_t offset) {
    if (f->fd < 0) {
        if (!f->error) f->error = EBADF;
        return false;
    }
    const unsigned char *p = data;
    while (size > 0) {
        size_t chunk = size > ((size_t)1 << 30) ? ((size_t)1 << 30) : size;
        if (offset > (uint64_t)INT64_MAX - chunk) {
            if (!f->error) f->error = EFBIG;
            return false;
        }
        ssize_t w = pwrite(f->fd, p, chunk, (off_t)offset);
        if (w < 0) {
            if (errno == EINTR) continue;
            if (!f->error) f->error = errno;
            return false;
        }
        if (w == 0) { /* no progress and no error: call it a full disk */
            if (!f->error) f->error = ENOSPC;
            return false;
        }
        p += w;
        size -= (size_t)w;
        offset += (uint64_t)w;
    }
    return true;
}

bool image_file_write(image_file *f, const void *data, size_t size) {
    if (!image_file_pwrite(f, data, size, f->offset)) return false;
    f->offset += size;
    return true;
}

void image_file_discard(image_file *f) {
    if (f->fd >= 0) close(f->fd);
    f->fd = -1;
    if (f->tmp_path) {
        unlink(f->tmp_path);
        free(f->tmp_path);
    }
    f->tmp_path = NULL;
}

illum_result image_file_commit(image_file *f, const illum_logger *logger) {
    int err = f->error;
    if (!err && f->fd < 0) err = EBADF;
    /* fsync before the rename, or a crash may leave an empty file under
     * the target's name. EINVAL: a file system without fsync. */
    if (!err && fsync(f->fd) != 0 && errno != EINVAL) err = errno;
    if (f->fd >= 0) {
        int c = close(f->fd);
        if (!err && c != 0 && errno != EINTR) err = errno;
        f->fd = -1;
    }
    if (!err && rename(f->tmp_path, f->path) != 0) err = errno;
    if (err) {
        image_log_write_error(logger, f->path, err, NULL);
        image_file_discard(f);
        return ILLUM_IO_ERROR;
    }
    free(f->tmp_path);
    f->tmp_path = NULL;
    return ILLUM_OK;
}
