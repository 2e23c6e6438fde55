#include "wholebody/worker.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

namespace saki::wholebody::internal {

namespace {

class Worker {
 public:
  // The worker, started on first use; null on a single-core machine or with
  // SAKI_SOLVER_THREADS=1 in the environment.
  static Worker* Get() {
    static const bool enabled = [] {
      const char* env = std::getenv("SAKI_SOLVER_THREADS");
      if (env != nullptr && std::string(env) == "1") return false;
      return std::thread::hardware_concurrency() >= 2;
    }();
    if (!enabled) return nullptr;
    static Worker worker;
    return &worker;
  }

  // Starts fn(context) on the worker unless another evaluation holds it (then false).
  bool TryPost(void (*fn)(void*), void* context) {
    if (claimed_.exchange(true, std::memory_order_acquire)) return false;
    fn_ = fn;
    context_ = context;
    error_ = nullptr;
    state_.store(kPosted, std::memory_order_release);
    std::lock_guard<std::mutex> lock(mutex_);  // a sleeping worker checks state_ under it
    wake_.notify_one();
    return true;
  }

  // Takes the posted job back if the worker has not started it (a sleeping worker wakes slowly:
  // the caller then runs the job itself, false), or waits for it (true). Either way the worker is
  // released; what the job threw on the worker is rethrown.
  bool Finish() {
    int posted = kPosted;
    if (state_.compare_exchange_strong(posted, kIdle, std::memory_order_acq_rel)) {
      claimed_.store(false, std::memory_order_release);
      return false;
    }
    if (!SpinUntil(kDone)) {
      std::unique_lock<std::mutex> lock(mutex_);
      finished_.wait(lock, [&] { return state_.load(std::memory_order_acquire) == kDone; });
    }
    const std::exception_ptr error = error_;
    state_.store(kIdle, std::memory_order_relaxed);
    claimed_.store(false, std::memory_order_release);
    if (error) std::rethrow_exception(error);
    return true;
  }

  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

 private:
  enum : int { kIdle, kPosted, kRunning, kDone };
  // Longer than a factorization between two evaluations of the cold benchmark (about 0.15 ms).
  static constexpr std::chrono::microseconds kSpin{300};

  Worker() : thread_([this] { Loop(); }) {}
  ~Worker() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }

  // Spins for at most kSpin (checking the clock every 64 polls); true once state_ is `state`.
  bool SpinUntil(int state) const {
    const auto until = std::chrono::steady_clock::now() + kSpin;
    for (int i = 1;; ++i) {
      if (state_.load(std::memory_order_acquire) == state) return true;
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
      if (i % 64 == 0 && std::chrono::steady_clock::now() > until) return false;
    }
  }

  void Loop() {
    for (;;) {
      if (!SpinUntil(kPosted)) {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock,
                   [&] { return stop_ || state_.load(std::memory_order_acquire) == kPosted; });
        if (stop_) return;
      }
      int posted = kPosted;
      if (!state_.compare_exchange_strong(posted, kRunning, std::memory_order_acq_rel)) {
        continue;  // taken back by the caller
      }
      try {
        fn_(context_);
      } catch (...) {
        error_ = std::current_exception();
      }
      state_.store(kDone, std::memory_order_release);
      std::lock_guard<std::mutex> lock(mutex_);  // a sleeping caller checks state_ under it
      finished_.notify_one();
    }
  }

  std::atomic<bool> claimed_{false};
  std::atomic<int> state_{kIdle};
  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  void (*fn_)(void*) = nullptr;
  void* context_ = nullptr;
  std::exception_ptr error_;
  bool stop_ = false;
  std::thread thread_;  // last: starts once the members above exist
};

}  // namespace

bool TryPostToWorker(void (*fn)(void*), void* context) {
  Worker* worker = Worker::Get();
  return worker != nullptr && worker->TryPost(fn, context);
}

bool FinishOnWorker() { return Worker::Get()->Finish(); }

}  // namespace saki::wholebody::internal
