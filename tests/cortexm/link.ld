/*
 * link.ld — MPS2 AN386 under qemu (Cortex-M4F): code and read-only data in
 * SSRAM1 at 0 (the vector table first), .data (copied by startup.c from
 * its load address after the code), .bss and the stack in SSRAM2/3 at
 * 0x20000000, the malloc heap in the 16 MiB PSRAM at 0x21000000 (_sbrk in
 * startup.c). newlib's start-up wants __bss_start__, __bss_end__,
 * __end__/end and __stack.
 */
MEMORY
{
    CODE  (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    DATA  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
    PSRAM (rwx) : ORIGIN = 0x21000000, LENGTH = 16M
}

ENTRY(reset_handler)

SECTIONS
{
    .vectors : { KEEP(*(.vectors)) } > CODE
    .text : {
        *(.text*)
        KEEP(*(.init))
        KEEP(*(.fini))
        *(.rodata*)
        . = ALIGN(4);
    } > CODE
    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > CODE
    .ARM.exidx : {
        __exidx_start = .;
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
        __exidx_end = .;
    } > CODE
    .preinit_array : {
        PROVIDE_HIDDEN(__preinit_array_start = .);
        KEEP(*(.preinit_array*))
        PROVIDE_HIDDEN(__preinit_array_end = .);
    } > CODE
    .init_array : {
        PROVIDE_HIDDEN(__init_array_start = .);
        KEEP(*(SORT(.init_array.*)))
        KEEP(*(.init_array*))
        PROVIDE_HIDDEN(__init_array_end = .);
    } > CODE
    .fini_array : {
        PROVIDE_HIDDEN(__fini_array_start = .);
        KEEP(*(SORT(.fini_array.*)))
        KEEP(*(.fini_array*))
        PROVIDE_HIDDEN(__fini_array_end = .);
    } > CODE

    .data : {
        . = ALIGN(8);
        __data_start__ = .;
        *(.data*)
        . = ALIGN(8);
        __data_end__ = .;
    } > DATA AT > CODE
    __data_load__ = LOADADDR(.data);

    .bss (NOLOAD) : {
        . = ALIGN(8);
        __bss_start__ = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(8);
        __bss_end__ = .;
    } > DATA
    __end__ = .;
    end = .;

    __stack = ORIGIN(DATA) + LENGTH(DATA);
    __heap_start__ = ORIGIN(PSRAM);
    __heap_end__ = ORIGIN(PSRAM) + LENGTH(PSRAM);
}
