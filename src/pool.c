/*
 * pool — worker threads (see pool.h): a generation counter starts a job, a
 * count of finished workers ends it. Both sides spin for up to SPIN_NS on
 * the counter before they sleep on a condition variable: a frame is a few
 * hundred short passes (a mesh's vertices, its chunks, the bands), and a
 * thread woken through the kernel for each arrived tens of microseconds
 * late to every one of them.
 *
 * Every job runs with subnormals flushed (x86: MXCSR FTZ and DAZ; aarch64:
 * FPCR.FZ), on the threads for their whole life and on the caller (worker
 * 0) for the duration of the job, its own mode restored afterwards. So no
 * worker meets a microcode assist, and all workers compute alike whatever
 * their count. ILLUM_FTZ=0 in the environment at pool_create leaves the
 * mode alone (tests compare the images with and without the flush).
 */
#include "pool.h"

#include <stdlib.h>
#include <string.h>

#if defined(__x86_64__) || defined(__i386__)
#include <xmmintrin.h>
#define FP_FLUSH_BITS 0x8040u /* MXCSR FTZ (bit 15) | DAZ (bit 6) */
static unsigned long fp_flush_enter(void) {
    unsigned old = _mm_getcsr();
    _mm_setcsr(old | FP_FLUSH_BITS);
    return old;
}
static void fp_flush_leave(unsigned long old) {
    _mm_setcsr((unsigned)old);
}
#elif defined(__aarch64__)
#define FP_FLUSH_BITS (1ul << 24) /* FPCR.FZ */
static unsigned long fp_flush_enter(void) {
    unsigned long old;
    __asm__ volatile("mrs %0, fpcr" : "=r"(old));
    __asm__ volatile("msr fpcr, %0" : : "r"(old | FP_FLUSH_BITS));
    return old;
}
static void fp_flush_leave(unsigned long old) {
    __asm__ volatile("msr fpcr, %0" : : "r"(old));
}
#else
static unsigned long fp_flush_enter(void) {
    return 0;
}
static void fp_flush_leave(unsigned long old) {
    (void)old;
}
#endif

unsigned long pool_fp_exact_enter(void) {
    unsigned long old = fp_flush_enter();
#if defined(FP_FLUSH_BITS)
    fp_flush_leave(old & ~(unsigned long)FP_FLUSH_BITS);
#endif
    return old;
}

void pool_fp_leave(unsigned long mode) {
    fp_flush_leave(mode);
}

/* The flush unless ILLUM_FTZ=0. */
static bool flush_wanted(void) {
    const char *e = getenv("ILLUM_FTZ");
    return !(e && strcmp(e, "0") == 0);
}

#ifndef ILLUM_THREADS
#define ILLUM_THREADS 1
#endif

#if ILLUM_THREADS
#include <pthread.h>
#include <stdatomic.h>
#include <time.h>
#include <unistd.h>

#define SPIN_NS 200000 /* 0.2 ms: the gaps between a frame's passes */

static int64_t now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static inline void cpu_relax(void) {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#elif defined(__aarch64__)
    __asm__ volatile("yield");
#endif
}

/* Spins until (*v == x) == equal (true) or SPIN_NS passed (false). */
static bool spin(const atomic_uint *v, unsigned x, bool equal) {
    int64_t end = 0;
    for (unsigned k = 0;; k++) {
        if ((atomic_load_explicit(v, memory_order_acquire) == x) == equal) return true;
        cpu_relax();
        if ((k & 63) == 63) {
            int64_t t = now_ns();
            if (!end) end = t + SPIN_NS;
            else if (t > end) return false;
        }
    }
}
#endif

struct pool {
    int n;
    bool ftz;
#if ILLUM_THREADS
    pthread_t threads[POOL_MAX_WORKERS];
    pthread_mutex_t lock;
    pthread_cond_t start, done;
    atomic_uint generation; /* the job's; bumped under lock */
    atomic_uint finished;   /* workers 1 … n − 1 done with it */
    bool quit;
    pool_job job;
    void *arg;
    struct worker_arg {
        struct pool *p;
        int id;
    } args[POOL_MAX_WORKERS];
#endif
};

int pool_workers(const pool *p) {
    return p->n;
}

#if ILLUM_THREADS
static void *worker_main(void *varg) {
    struct worker_arg *wa = varg;
    pool *p = wa->p;
    unsigned seen = 0;
    if (p->ftz) fp_flush_enter(); /* for the thread's life */
    for (;;) {
        if (!spin(&p->generation, seen, false)) {
            pthread_mutex_lock(&p->lock);
            while (atomic_load(&p->generation) == seen && !p->quit)
                pthread_cond_wait(&p->start, &p->lock);
            pthread_mutex_unlock(&p->lock);
        }
        pthread_mutex_lock(&p->lock); /* quit, job and arg: written under it */
        bool quit = p->quit;
        seen = atomic_load(&p->generation);
        pool_job job = p->job;
        void *arg = p->arg;
        pthread_mutex_unlock(&p->lock);
        if (quit) return NULL;
        job(arg, wa->id);
        pthread_mutex_lock(&p->lock);
        if (atomic_fetch_add(&p->finished, 1) + 1 == (unsigned)p->n - 1) pthread_cond_signal(&p->done);
        pthread_mutex_unlock(&p->lock);
    }
}

int pool_cpus(void) {
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > POOL_MAX_WORKERS ? POOL_MAX_WORKERS : (int)n;
}

size_t pool_bytes(void) {
    return sizeof(pool);
}

illum_result pool_create(int n, const illum_allocator *a, pool **out) {
    *out = NULL;
    if (n < 1 || n > POOL_MAX_WORKERS) return ILLUM_INVALID_ARGUMENT;
    pool *p = illum_alloc(a, sizeof *p);
    if (!p) return ILLUM_OUT_OF_MEMORY;
    memset(p, 0, sizeof *p);
    p->n = 1;
    p->ftz = flush_wanted();
    pthread_mutex_init(&p->lock, NULL);
    pthread_cond_init(&p->start, NULL);
    pthread_cond_init(&p->done, NULL);
    for (int i = 1; i < n; i++) {
        p->args[i] = (struct worker_arg){p, i};
        if (pthread_create(&p->threads[i], NULL, worker_main, &p->args[i]) != 0) {
            pool_destroy(p, a);
            return ILLUM_OUT_OF_MEMORY;
        }
        p->n = i + 1;
    }
    *out = p;
    return ILLUM_OK;
}

void pool_destroy(pool *p, const illum_allocator *a) {
    if (!p) return;
    pthread_mutex_lock(&p->lock);
    p->quit = true;
    pthread_cond_broadcast(&p->start);
    pthread_mutex_unlock(&p->lock);
    for (int i = 1; i < p->n; i++) pthread_join(p->threads[i], NULL);
    pthread_mutex_destroy(&p->lock);
    pthread_cond_destroy(&p->start);
    pthread_cond_destroy(&p->done);
    illum_free(a, p);
}

void pool_run(pool *p, pool_job job, void *arg) {
    if (p->n > 1) {
        pthread_mutex_lock(&p->lock);
        p->job = job;
        p->arg = arg;
        atomic_store(&p->finished, 0);
        atomic_fetch_add_explicit(&p->generation, 1, memory_order_release);
        pthread_cond_broadcast(&p->start);
        pthread_mutex_unlock(&p->lock);
    }
    unsigned long mode = p->ftz ? fp_flush_enter() : 0;
    job(arg, 0);
    if (p->ftz) fp_flush_leave(mode);
    if (p->n > 1) {
        const unsigned all = (unsigned)p->n - 1;
        if (!spin(&p->finished, all, true)) {
            pthread_mutex_lock(&p->lock);
            while (atomic_load(&p->finished) != all) pthread_cond_wait(&p->done, &p->lock);
            pthread_mutex_unlock(&p->lock);
        }
    }
}
#else
int pool_cpus(void) {
    return 1;
}

size_t pool_bytes(void) {
    return sizeof(pool);
}

illum_result pool_create(int n, const illum_allocator *a, pool **out) {
    *out = NULL;
    if (n < 1 || n > POOL_MAX_WORKERS) return ILLUM_INVALID_ARGUMENT;
    pool *p = illum_alloc(a, sizeof *p);
    if (!p) return ILLUM_OUT_OF_MEMORY;
    p->n = 1;
    p->ftz = flush_wanted();
    *out = p;
    return ILLUM_OK;
}

void pool_destroy(pool *p, const illum_allocator *a) {
    illum_free(a, p);
}

void pool_run(pool *p, pool_job job, void *arg) {
    unsigned long mode = p->ftz ? fp_flush_enter() : 0;
    job(arg, 0);
    if (p->ftz) fp_flush_leave(mode);
}
#endif
