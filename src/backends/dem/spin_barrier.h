// A sense-reversing spin barrier for the DEM step's phases.
//
// Why not `#pragma omp barrier`: libgomp's barrier spins briefly and then sleeps in a futex, and
// on a virtual machine the wake-up costs 6-10 us (measured here, 2026-12-16; 1.4 us with
// OMP_WAIT_POLICY=active, which must be set before the program starts). The step has two to
// three barriers per ~100 us, so that alone costs 20 %. This barrier spins with a pause
// instruction and yields the core after a while, so an oversubscribed machine still progresses.
#pragma once
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

namespace drumsim::dem {

// Spins until done() holds: a pause instruction per try, and after 16k tries a yield of the core
// per try, so an oversubscribed machine still progresses. The one waiting policy of the step.
template <class Done>
void spin_until(Done done) {
  constexpr int kSpinsBeforeYield = 1 << 14;
  for (int spins = 0; !done(); ++spins) {
    if (spins < kSpinsBeforeYield) {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    } else {
      std::this_thread::yield();
    }
  }
}

class SpinBarrier {
 public:
  // Not thread-safe: call while no thread waits.
  void reset(int threads) {
    threads_ = threads;
    count_.store(0, std::memory_order_relaxed);
  }

  void wait() {
    if (threads_ <= 1) return;
    const unsigned generation = generation_.load(std::memory_order_acquire);
    if (count_.fetch_add(1, std::memory_order_acq_rel) + 1 == threads_) {
      count_.store(0, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_release);
      return;
    }
    spin_until([&] { return generation_.load(std::memory_order_acquire) != generation; });
  }

 private:
  int threads_ = 1;
  alignas(64) std::atomic<int> count_{0};
  alignas(64) std::atomic<unsigned> generation_{0};
};

// One flag per thread that others can wait for: thread t publishes "done for token" with
// signal(t, token) (release); others spin in wait(t, token) (acquire) until it has. Tokens only
// grow, so a flag never needs resetting.
class ReadyFlags {
 public:
  void reset(int threads) { flags_.reset(new Flag[threads]); }
  void signal(int t, std::int64_t token) {
    flags_[t].token.store(token, std::memory_order_release);
  }
  bool ready(int t, std::int64_t token) const {
    return flags_[t].token.load(std::memory_order_acquire) >= token;
  }
  void wait(int t, std::int64_t token) const {
    spin_until([&] { return ready(t, token); });
  }

 private:
  struct alignas(64) Flag {
    std::atomic<std::int64_t> token{0};
  };
  std::unique_ptr<Flag[]> flags_;
};

}  // namespace drumsim::dem
