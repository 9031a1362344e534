/*
 * cli_analytic — the `--analytic` branch of `illum render` (main.c parses
 * the options and calls this): the exact spheres ray-cast in double
 * (analytic.h), written like a rendered frame (EXR, optional PNG preview,
 * the same exposure and clamp). Options of the rasteriser (mode,
 * precision, ISA, threads, reference) do not apply and are ignored.
 */
#include "tools/analytic.h"
#include "cli.h"
#include "cli_commands.h"

#include <stdio.h>
#include <time.h>

int cli_render_analytic(const illum_scene *scene, const char *name, const illum_renderer_desc *desc,
                        const illum_output_options *output, bool auto_exposure, const char *out,
                        const char *png, bool verbose) {
    cli_log_state state = {.verbose = verbose};
    illum_logger log = cli_logger(&state);
    analytic_desc ad = {.width = desc->width, .height = desc->height, .specular = desc->specular,
                        .depth = desc->depth, .logger = log};
    illum_image img;
    double t0 = cli_now_ms();
    illum_result res = analytic_render(scene, &ad, &img);
    double ms = cli_now_ms() - t0;
    if (res != ILLUM_OK) {
        if (!state.errors)
            fprintf(stderr, "illum: error: %s: analytic render failed (%s)\n", name, illum_result_str(res));
        return 1;
    }
    illum_output_options o = *output;
    o.logger = log;
    if (auto_exposure) o.exposure = illum_image_auto_exposure(&img);
    res = illum_image_write_exr(&img, out, &o);
    if (res == ILLUM_OK && png) {
        res = illum_image_write_png(&img, png, &o);
        if (res != ILLUM_OK) remove(out); /* all or nothing */
    }
    if (res != ILLUM_OK) {
        if (!state.errors) fprintf(stderr, "illum: error: writing the image failed (%s)\n", illum_result_str(res));
    } else {
        printf("%s: %s %dx%d analytic spheres, %.1f ms%s%s\n", out, name, img.width, img.height, ms,
               png ? ", preview " : "", png ? png : "");
    }
    illum_image_release(&img);
    return res == ILLUM_OK ? 0 : 1;
}
