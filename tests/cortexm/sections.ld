/*
 * sections.ld — the sections of the Cortex-M programs, included by link.ld
 * (MPS2 AN386, Cortex-M4F) and link-an547.ld (MPS3 AN547, Cortex-M55),
 * which define the MEMORY regions CODE, DATA and PSRAM: code and read-only
 * data in CODE (the vector table first), .data (copied by startup.c from
 * its load address after the code), .bss and the stack in DATA, the malloc
 * heap in PSRAM (_sbrk in startup.c). newlib's start-up wants __bss_start__,
 * __bss_end__, __end__/end and __stack.
 */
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
