/*
 * link-an547.ld — MPS3 AN547 under qemu (Cortex-M55, make test-helium): code
 * and read-only data in the 512 KiB ITCM at 0, .data, .bss and the stack in
 * the 512 KiB DTCM at 0x20000000, the malloc heap in the first 16 MiB of
 * the DDR at 0x60000000. The sections: sections.ld (link with
 * -L tests/cortexm).
 */
MEMORY
{
    CODE  (rx)  : ORIGIN = 0x00000000, LENGTH = 512K
    DATA  (rwx) : ORIGIN = 0x20000000, LENGTH = 512K
    PSRAM (rwx) : ORIGIN = 0x60000000, LENGTH = 16M
}

INCLUDE sections.ld
