/*
 * pool — the renderer's worker threads. pool_run() runs one job on every
 * worker (the calling thread is worker 0) and returns when all are done;
 * jobs split their work through an atomic counter of their own.
 *
 * Built with ILLUM_THREADS=0 there are no threads: one worker, the caller.
 */
#ifndef ILLUM_POOL_H
#define ILLUM_POOL_H

#include "common.h"

#define POOL_MAX_WORKERS 32

typedef struct pool pool;
typedef void (*pool_job)(void *arg, int worker);

/* n workers (1 … POOL_MAX_WORKERS), n − 1 threads. */
illum_result pool_create(int n, const illum_allocator *a, pool **out);
/* Bytes pool_create takes from the allocator (threads' own stacks are the
 * system's). */
size_t pool_bytes(void);
void pool_destroy(pool *p, const illum_allocator *a);
int pool_workers(const pool *p);
void pool_run(pool *p, pool_job job, void *arg);

/* The number of online CPUs (1 without threads). */
int pool_cpus(void);

/* The IEEE mode (subnormals neither flushed nor read as zero) on the
 * calling thread, for code whose results must not depend on the thread
 * it runs on — the file writers, which band callbacks call on the
 * workers; returns the mode for pool_fp_leave to restore. */
unsigned long pool_fp_exact_enter(void);
void pool_fp_leave(unsigned long mode);

#endif
