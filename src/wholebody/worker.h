#pragma once

// The solver's second thread (internal to wholebody/): one process-wide worker that runs half of
// an evaluation (Evaluator::SplitEvaluations), half of a factorization or solve (BandedSolver),
// or the timing of a solved path while its errors are measured (Solve, Replan), claimed by one
// caller at a time. A solve hands it work every few tens of microseconds, and waking a
// sleeping thread costs tens of microseconds on a VM, so both sides spin briefly before they sleep
// on a condition variable. Nothing here allocates. Whatever runs here computes the same numbers as
// when the caller runs it itself: results never depend on the threads the machine has.

namespace saki::wholebody::internal {

// Starts fn(context) on the worker unless it is claimed by another caller, the machine has one
// core, or SAKI_SOLVER_THREADS=1 is set (then false: the caller runs the job itself).
bool TryPostToWorker(void (*fn)(void*), void* context);

// After a successful post: takes the job back if the worker has not started it (false: the caller
// runs it itself), or waits for it (true). Either way the worker is released; what the job threw
// on the worker is rethrown.
bool FinishOnWorker();

template <class F>
bool RunOnWorker(F& job) {
  return TryPostToWorker([](void* context) { (*static_cast<F*>(context))(); }, &job);
}

// Runs `there` on the worker while `here` runs on this thread, and returns when both are done
// (each exactly once, whichever thread ran `there`).
template <class A, class B>
void RunBoth(A& here, B& there) {
  const bool posted = RunOnWorker(there);
  try {
    here();
  } catch (...) {
    if (posted && !FinishOnWorker()) there();
    throw;
  }
  if (!posted || !FinishOnWorker()) there();
}

// Runs `here` on this thread and, if the worker is free and takes it in time, `there` on the
// worker meanwhile (speculative work: nothing runs `there` otherwise). True when `there` ran.
template <class A, class B>
bool RunHereMaybeThere(A& here, B& there) {
  const bool posted = RunOnWorker(there);
  try {
    here();
  } catch (...) {
    if (posted) FinishOnWorker();
    throw;
  }
  return posted && FinishOnWorker();
}

}  // namespace saki::wholebody::internal
