/*
 * main — the illum program: `illum render`, `info`, `gen`, `bench`,
 * `compare`, `modes`, `view`, each in its cli_*.c (cli_commands.h). Each problem is
 * one line on stderr and a non-zero exit status.
 */
#include "cli_commands.h"
#include "illum/illum.h"

#include <stdio.h>
#include <string.h>

static const char USAGE[] =
    "usage: illum <command> [options]\n"
    "\n"
    "commands:\n"
    "  render [SCENE]       render a scene to OpenEXR (and a PNG preview)\n"
    "  info SCENE           summary of a scene: meshes, materials, lights, cameras\n"
    "  gen NAME OUT.gltf    write a built-in scene as glTF 2.0\n"
    "  bench [SCENE]        time frames of one configuration (one JSON line)\n"
    "  compare A.exr B.exr  image error of B against A (max, RMS, PSNR, heatmap)\n"
    "  modes [SCENE]        contact sheet: flat, Gouraud, Phong, reference, errors\n"
    "  view [SCENE]         a window: modes side by side, error overlay, frame time\n"
    "\n"
    "SCENE is a .gltf or .glb file, or a built-in scene: spheres-S (S stacks,\n"
    "2 <= S <= 1024) or overdraw-L (1 <= L <= 4096); the default is spheres-64.\n"
    "\n"
    "  illum --help | illum <command> --help | illum --version\n";
int main(int argc, char **argv) {
    if (argc < 2) {
        fputs(USAGE, stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        fputs(USAGE, stdout);
        return 0;
    }
    if (!strcmp(cmd, "--version")) {
        printf("illum %s\n", ILLUM_VERSION_STRING);
        return 0;
    }
    if (!strcmp(cmd, "render")) return cli_render(argc - 1, argv + 1);
    if (!strcmp(cmd, "info")) return cli_info(argc - 1, argv + 1);
    if (!strcmp(cmd, "gen")) return cli_gen(argc - 1, argv + 1);
    if (!strcmp(cmd, "bench")) return cli_bench(argc - 1, argv + 1);
    if (!strcmp(cmd, "compare")) return cli_compare(argc - 1, argv + 1);
    if (!strcmp(cmd, "modes")) return cli_modes(argc - 1, argv + 1);
    if (!strcmp(cmd, "view")) return cli_view(argc - 1, argv + 1);
    fprintf(stderr, "illum: error: unknown command: %s (illum --help)\n", cmd);
    return 2;
}
