/*
 * startup — what a bare-metal Cortex-M4F program needs before newlib's
 * _start (which clears .bss, sets up semihosting and calls main): the
 * vector table at address 0 (initial stack pointer, reset handler, fault
 * handlers that end the run with an error through semihosting), the FPU
 * switched on, .data copied from its load address; and the services the
 * core and newlib want from the platform: _sbrk for malloc (the heap in
 * the board's 16 MiB PSRAM, link.ld); posix_memalign, which newlib 3.3's
 * aligned_alloc calls but does not have (here from its memalign); and
 * clock_gettime (render.c times its stages; newlib declares it with
 * _POSIX_TIMERS but has none), here from clock(), the semihosting clock in
 * centiseconds.
 *
 * Boards: qemu-system-arm -M mps2-an386 (MPS2 AN386, Cortex-M4F; link.ld)
 * and -M mps3-an547 (MPS3 AN547, Cortex-M55, whose MVE registers the same
 * CPACR bits switch on; link-an547.ld).
 */
#include <errno.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <time.h>

void reset_handler(void);
void fault_handler(void);
void *_sbrk(ptrdiff_t incr);
size_t cortexm_heap_used(void);
int posix_memalign(void **out, size_t align, size_t size);
void *memalign(size_t align, size_t size); /* newlib's, in <malloc.h> */
extern void _start(void);

/* From link.ld. */
extern char __stack[], __data_start__[], __data_end__[], __data_load__[];
extern char __heap_start__[], __heap_end__[];

/* Semihosting SYS_EXIT (0x18) with ADP_Stopped_RunTimeErrorUnknown: qemu
 * exits with status 1. */
void fault_handler(void) {
    register uint32_t op __asm__("r0") = 0x18, arg __asm__("r1") = 0x20023;
    __asm__ volatile("bkpt 0xab" : : "r"(op), "r"(arg) : "memory");
    for (;;) {
    }
}

void reset_handler(void) {
    /* CPACR (0xE000ED88): CP10 and CP11 full access (bits 20–23), before
     * the first floating-point instruction. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" : : : "memory");
    for (char *d = __data_start__, *s = __data_load__; d < __data_end__;) *d++ = *s++;
    _start();
    fault_handler(); /* _start calls exit, never returns */
}

/* Initial SP, reset, NMI, HardFault, MemManage, BusFault, UsageFault. */
__attribute__((section(".vectors"), used)) static void (*const vectors[])(void) = {
    (void (*)(void))(uintptr_t)__stack, reset_handler, fault_handler, fault_handler,
    fault_handler, fault_handler, fault_handler,
};

static char *brk = __heap_start__, *brk_max = __heap_start__;

/* The most heap malloc held at once (it gives the top back through a
 * negative increment); main.c prints it. */
size_t cortexm_heap_used(void) {
    return (size_t)(brk_max - __heap_start__);
}

/* What newlib calls is kept (used) through link-time optimisation, which
 * decides before newlib's members that call it are pulled in. */
__attribute__((used)) void *_sbrk(ptrdiff_t incr) {
    if (incr > __heap_end__ - brk || incr < __heap_start__ - brk) {
        errno = ENOMEM;
        return (void *)-1;
    }
    char *old = brk;
    brk += incr;
    if (brk > brk_max) brk_max = brk;
    return old;
}

__attribute__((used)) int clock_gettime(clockid_t id, struct timespec *ts) {
    (void)id;
    clock_t c = clock();
    ts->tv_sec = (time_t)(c / CLOCKS_PER_SEC);
    ts->tv_nsec = (long)(c % CLOCKS_PER_SEC) * (1000000000L / CLOCKS_PER_SEC);
    return 0;
}

__attribute__((used)) int posix_memalign(void **out, size_t align, size_t size) {
    void *p = memalign(align, size);
    if (!p) return ENOMEM;
    *out = p;
    return 0;
}
