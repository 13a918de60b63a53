module;
#include <cstddef>
export module mimic.core:threads;

export namespace mimic::core {

/// A task over an index range [begin, end) with its caller's context; a plain function pointer so
/// that handing work to the pool never allocates.
using RangeTask = void (*)(void* ctx, int begin, int end);

/// The process's worker threads (`--threads N`: N − 1 workers plus the calling thread). Work is split
/// statically: of n indices, thread t of T runs [t·n/T, (t+1)·n/T). Callers give each index its own
/// outputs and never reduce across indices, so results are bitwise identical for every N (no split
/// reduction whose order depends on N). Nested calls from inside a task run inline on that thread.
/// Never allocates after set_threads.
void set_threads(int n);
/// The thread count set_threads chose (1 until it is called).
int threads();
/// Runs task(ctx, begin, end) over [0, n) in at most threads() contiguous ranges of at least `grain`
/// indices each, and returns when all are done. n ≤ grain (or one thread) runs inline.
void parallel_for(int n, int grain, RangeTask task, void* ctx);

}  // namespace mimic::core
