/*
 * link.ld — MPS2 AN386 under qemu (Cortex-M4F): code and read-only data in
 * SSRAM1 at 0, .data, .bss and the stack in SSRAM2/3 at 0x20000000, the
 * malloc heap in the 16 MiB PSRAM at 0x21000000. The sections: sections.ld
 * (link with -L tests/cortexm).
 */
MEMORY
{
    CODE  (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    DATA  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
    PSRAM (rwx) : ORIGIN = 0x21000000, LENGTH = 16M
}

INCLUDE sections.ld
