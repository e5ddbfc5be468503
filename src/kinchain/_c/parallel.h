/* Work shared among threads, started for each call and joined before it returns.
 *
 * No thread outlives a call, so a process may fork at any time (multiprocessing's default
 * on Linux) and the child computes in parallel too; a persistent pool such as GNU OpenMP's
 * deadlocks there. Starting a thread costs ~10-30 us, so callers go parallel only above
 * a size where the work is much larger than that.
 */
#ifndef KINCHAIN_PARALLEL_H
#define KINCHAIN_PARALLEL_H

#include <stddef.h>

/* Task `task` of `job`, with the calling thread's scratch; 0, or a status that stops the
 * remaining tasks and is returned by parallel_run. */
typedef int (*TaskFn)(const void *job, ptrdiff_t task, void *scratch);

/* Prepares a thread's scratch (NULL: nothing to do). */
typedef void (*ScratchInit)(const void *job, void *scratch);

/* Runs tasks 0..tasks-1 on up to `threads` threads (the caller included), each with its own
 * zero-initialised scratch of `scratch_bytes`. Returns 0, the status of a failed task, or
 * -2 if no scratch could be allocated. Call it without the GIL. */
int parallel_run(const void *job, ptrdiff_t tasks, TaskFn fn, size_t scratch_bytes,
                 ScratchInit init, int threads);

/* Threads used by large batches: KINCHAIN_NUM_THREADS, else OMP_NUM_THREADS, else the
 * processors online; kinchain_set_threads overrides them. */
int kinchain_threads(void);
void kinchain_set_threads(int n);

#endif
