/* Work shared between the calling thread and a pool of helper threads (parallel.c).
 *
 * The helpers are started by the first parallel call and live as long as the process,
 * asleep between jobs; a job is done when parallel_run returns. A process may fork at any
 * time (multiprocessing's default on Linux): the child has no helpers, and an atfork
 * handler resets the pool, which the child's first parallel call starts again (a pool
 * without such a handler, as GNU OpenMP's, deadlocks there). Waking the helpers costs
 * ~20-100 us, so callers go parallel only above a size where the work is much larger.
 */
#ifndef KINCHAIN_PARALLEL_H
#define KINCHAIN_PARALLEL_H

#include <stddef.h>

#define MAX_THREADS 256 /* at most, per call (set_threads and the environment are clamped) */

/* Task `task` of `job`, with the calling thread's scratch; 0, or a status that stops the
 * remaining tasks and is returned by parallel_run. */
typedef int (*TaskFn)(const void *job, ptrdiff_t task, void *scratch);

/* Prepares a thread's scratch (NULL: nothing to do). */
typedef void (*ScratchInit)(const void *job, void *scratch);

/* Runs tasks 0..tasks-1 on up to `threads` threads (the caller included), each with its own
 * zero-initialised scratch of `scratch_bytes`. Returns 0, the status of a failed task, or
 * -2 if no scratch could be allocated. Plain C: the Python bindings release the GIL around
 * the kernels that call it on large batches. */
int parallel_run(const void *job, ptrdiff_t tasks, TaskFn fn, size_t scratch_bytes,
                 ScratchInit init, int threads);

/* Threads used by large batches: KINCHAIN_NUM_THREADS, else OMP_NUM_THREADS, else the
 * processors online; kinchain_set_threads overrides them. */
int kinchain_threads(void);
void kinchain_set_threads(int n);

#endif
