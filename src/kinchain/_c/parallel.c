/* parallel.h: a persistent pool of POSIX helper threads (the caller alone where they are
 * missing). */
#define _POSIX_C_SOURCE 200809L /* pthreads, sysconf */
#include "parallel.h"

#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#if defined(__unix__) || defined(__APPLE__)
#include <pthread.h>
#include <stdint.h>
#include <unistd.h>
#define HAVE_PTHREADS 1
#endif


typedef struct {
    const void *job;
    ptrdiff_t tasks;
    TaskFn fn;
    size_t scratch_bytes;
    ScratchInit init;
    atomic_ptrdiff_t next;
    atomic_int status;
} Shared;

static void *worker(void *arg)
{
    Shared *sh = arg;
    void *scratch = calloc(1, sh->scratch_bytes ? sh->scratch_bytes : 1);
    if (!scratch) {
        int expected = 0;
        atomic_compare_exchange_strong(&sh->status, &expected, -2);
        return NULL;
    }
    if (sh->init) sh->init(sh->job, scratch);
    for (;;) {
        if (atomic_load_explicit(&sh->status, memory_order_relaxed)) break;
        const ptrdiff_t t = atomic_fetch_add(&sh->next, 1);
        if (t >= sh->tasks) break;
        const int s = sh->fn(sh->job, t, scratch);
        if (s) {
            int expected = 0;
            atomic_compare_exchange_strong(&sh->status, &expected, s);
        }
    }
    free(scratch);
    return NULL;
}

#ifdef HAVE_PTHREADS
/* ------------------------------------------------------------------ the helper threads
 * Helpers wait for jobs on a condition variable and live as long as the process; a job
 * names how many of them take part. After fork() the child has none of them (only the
 * forking thread survives): the atfork handler resets the pool, which the child's first
 * parallel call starts again. A call that finds the pool busy (another Python thread is
 * in a parallel call) runs on its own thread. */
static pthread_mutex_t mu = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t wake = PTHREAD_COND_INITIALIZER; /* a new job */
static pthread_cond_t done = PTHREAD_COND_INITIALIZER; /* the helpers finished it */
static int helpers_started = 0;
static int fork_handler = 0;
static atomic_ulong generation = 0; /* jobs posted */
static Shared *current = NULL;
static int wanted = 0;  /* helpers taking part in the current job */
static atomic_int running = 0; /* of those, still working */

/* Waking a sleeping thread costs ~50-100 us on a virtual machine, more than a small job:
 * helpers and the caller first spin (~0.5 ms) on the job counter, then sleep. */
#define SPINS 10000
static inline void pause_cpu(void)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
}

static unsigned long born[MAX_THREADS]; /* the generation before each helper's first job */

static void *helper(void *arg)
{
    const int id = (int)(intptr_t)arg;
    pthread_mutex_lock(&mu);
    unsigned long seen = born[id]; /* not `generation`: the job it was started for is newer */
    pthread_mutex_unlock(&mu);
    for (;;) {
        for (int i = 0; i < SPINS && atomic_load(&generation) == seen; i++) pause_cpu();
        pthread_mutex_lock(&mu);
        while (atomic_load(&generation) == seen) pthread_cond_wait(&wake, &mu);
        seen = atomic_load(&generation);
        Shared *sh = id < wanted ? current : NULL; /* NULL: not needed for this job */
        pthread_mutex_unlock(&mu);
        if (!sh) continue;
        worker(sh);
        if (atomic_fetch_sub(&running, 1) == 1) {
            pthread_mutex_lock(&mu);
            pthread_cond_signal(&done);
            pthread_mutex_unlock(&mu);
        }
    }
    return NULL;
}

static void after_fork_in_child(void)
{
    pthread_mutex_init(&mu, NULL);
    pthread_cond_init(&wake, NULL);
    pthread_cond_init(&done, NULL);
    helpers_started = 0;
    current = NULL;
    wanted = 0;
    atomic_store(&running, 0);
}

/* Start helpers up to n (with mu held); returns how many there are. */
static int start_helpers(int n)
{
    if (!fork_handler) fork_handler = pthread_atfork(NULL, NULL, after_fork_in_child) == 0;
    if (!fork_handler) return 0; /* without the handler a fork could hang: no helpers */
    while (helpers_started < n) {
        pthread_t t;
        pthread_attr_t attr;
        pthread_attr_init(&attr);
        pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED);
        born[helpers_started] = generation;
        const int err = pthread_create(&t, &attr, helper, (void *)(intptr_t)helpers_started);
        pthread_attr_destroy(&attr);
        if (err) break;
        helpers_started++;
    }
    return helpers_started;
}
#endif

int parallel_run(const void *job, ptrdiff_t tasks, TaskFn fn, size_t scratch_bytes,
                 ScratchInit init, int threads)
{
    Shared sh = {job, tasks, fn, scratch_bytes, init, 0, 0};
    if (threads > tasks) threads = (int)tasks;
    if (threads > MAX_THREADS) threads = MAX_THREADS;
#ifdef HAVE_PTHREADS
    if (threads > 1 && pthread_mutex_trylock(&mu) == 0) {
        if (current == NULL) {
            const int n = start_helpers(threads - 1);
            current = &sh;
            wanted = n < threads - 1 ? n : threads - 1;
            atomic_store(&running, wanted);
            atomic_fetch_add(&generation, 1);
            pthread_cond_broadcast(&wake);
            pthread_mutex_unlock(&mu);
            worker(&sh); /* the calling thread works too */
            for (int i = 0; i < SPINS && atomic_load(&running) > 0; i++) pause_cpu();
            pthread_mutex_lock(&mu);
            while (atomic_load(&running) > 0) pthread_cond_wait(&done, &mu);
            current = NULL;
            pthread_mutex_unlock(&mu);
            return atomic_load(&sh.status);
        }
        pthread_mutex_unlock(&mu);
    }
#else
    (void)threads;
#endif
    worker(&sh);
    return atomic_load(&sh.status);
}

static atomic_int chosen = 0; /* 0: not set */

static int from_env(const char *name)
{
    const char *v = getenv(name);
    if (!v || !*v) return 0;
    char *end;
    long n = strtol(v, &end, 10);
    return (*end == '\0' || *end == ',') && n >= 1 && n <= MAX_THREADS ? (int)n : 0;
}

int kinchain_threads(void)
{
    int n = atomic_load(&chosen);
    if (n) return n;
    n = from_env("KINCHAIN_NUM_THREADS");
    if (!n) n = from_env("OMP_NUM_THREADS");
#ifdef HAVE_PTHREADS
    if (!n) {
        long cpus = sysconf(_SC_NPROCESSORS_ONLN);
        n = cpus >= 1 ? (cpus <= MAX_THREADS ? (int)cpus : MAX_THREADS) : 1;
    }
#endif
    return n >= 1 ? n : 1;
}

void kinchain_set_threads(int n) { atomic_store(&chosen, n < 1 ? 1 : n > MAX_THREADS ? MAX_THREADS : n); }
