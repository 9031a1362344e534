/*
 * names — the name of every value of the public enums, one table per enum
 * (illum.h): what the CLI's options take and print, what ILLUM_ISA reads,
 * what the kernel variant string says. Index 0 is "default", as each
 * enum's DEFAULT; a name function gives "unknown" for a value out of
 * range, a parse function the enum's _COUNT for an unknown name. Part of
 * the embedded core: no allocation, no state.
 */
#include "illum/illum.h"

#include <assert.h>
#include <string.h>

/* Index of name in names[0 … count), or count. */
static int find(const char *name, const char *const *names, int count) {
    assert(name);
    for (int i = 0; i < count; i++)
        if (strcmp(name, names[i]) == 0) return i;
    return count;
}

/* NAMES(type, PREFIX, names…): the table of illum_<type>, checked to hold
 * one name per value, and illum_<type>_name / illum_<type>_parse. */
#define NAMES(type, PREFIX, ...)                                                                 \
    static const char *const type##_names[] = {__VA_ARGS__};                                     \
    _Static_assert(sizeof type##_names / sizeof type##_names[0] == PREFIX##_COUNT,               \
                   "one name for each value of illum_" #type);                                   \
    const char *illum_##type##_name(illum_##type value) {                                        \
        return (unsigned)value < PREFIX##_COUNT ? type##_names[value] : "unknown";               \
    }                                                                                            \
    illum_##type illum_##type##_parse(const char *name) {                                        \
        return (illum_##type)find(name, type##_names, PREFIX##_COUNT);                           \
    }

NAMES(light_type, ILLUM_LIGHT, "default", "directional", "point", "spot")
NAMES(projection, ILLUM_PROJECTION, "default", "perspective", "orthographic")
NAMES(shading, ILLUM_SHADING, "default", "flat", "gouraud", "phong")
NAMES(specular, ILLUM_SPECULAR, "default", "phong", "blinn")
NAMES(precision, ILLUM_PRECISION, "default", "exact", "half", "fast")
NAMES(isa, ILLUM_ISA, "default", "scalar", "sse2", "avx2", "avx512", "neon", "mve")
NAMES(pixel_format, ILLUM_PIXEL_FORMAT, "default", "rgba32f", "rgba16f", "rgba8-srgb", "rgb565")
NAMES(wrap, ILLUM_WRAP, "default", "repeat", "mirrored-repeat", "clamp")
NAMES(filter, ILLUM_FILTER, "default", "nearest", "linear", "nearest-mipmap-nearest",
      "linear-mipmap-nearest", "nearest-mipmap-linear", "linear-mipmap-linear")
NAMES(compression, ILLUM_COMPRESSION, "default", "none", "rle", "zips", "zip", "piz")
