// Spin barrier and ready flags for the DEM step's phases.
//
// Why not `#pragma omp barrier`: libgomp's barrier spins briefly and then sleeps in a futex, and
// on a virtual machine the wake-up costs 6-10 us (measured here, 2026-12-16; 1.4 us with
// OMP_WAIT_POLICY=active, which must be set before the program starts), against a step of
// ~50 us. These spin with a pause instruction and yield the core after a while, so an
// oversubscribed machine still progresses.
#pragma once
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "core/page_vector.h"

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

// An all-to-all barrier on flags: thread t counts the barriers it has reached in a cache line of
// its own (a plain release store: no locked instruction, which would first drain the store
// buffer and then fetch a shared counter line from the other core) and spins until every other
// thread's count has caught up. A thread can be at most one barrier ahead of another, so
// "count >= mine" means "has arrived here". Each line also carries a Payload that its thread
// writes before it arrives and the others read after they have passed: what a thread tells the
// others about a step crosses cores on the same line as its arrival.
template <class Payload>
class SpinBarrier {
 public:
  // Not thread-safe: call while no thread waits. Keeps the payloads unless `threads` changes.
  void reset(int threads) {
    if (threads != threads_) {
      threads_ = threads;
      slots_.reset(new Slot[threads]);
    }
  }

  void wait(int t) {
    if (threads_ <= 1) return;
    const std::uint64_t arrived = slots_[t].arrived.load(std::memory_order_relaxed) + 1;
    slots_[t].arrived.store(arrived, std::memory_order_release);
    for (int u = 0; u < threads_; ++u)
      if (u != t)
        spin_until([&] { return slots_[u].arrived.load(std::memory_order_acquire) >= arrived; });
  }

  Payload& payload(int t) { return slots_[t].payload; }
  const Payload& payload(int t) const { return slots_[t].payload; }

 private:
  struct alignas(kLinePairBytes) Slot {
    std::atomic<std::uint64_t> arrived{0};
    Payload payload;
  };
  int threads_ = 0;
  std::unique_ptr<Slot[]> slots_;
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
  struct alignas(kLinePairBytes) Flag {
    std::atomic<std::int64_t> token{0};
  };
  std::unique_ptr<Flag[]> flags_;
};

}  // namespace drumsim::dem
