#pragma once
// A barrier for the threads of one parallel region that waits by spinning
// first, and sleeps only when the wait gets long.
//
// Why not `#pragma omp barrier`: libgomp's barrier wakes the waiting threads
// with a futex system call every time, even when they are spinning. Measured
// on this 2-core machine (OMP_NUM_THREADS=2, a million barriers in a row):
// 1.5 µs a barrier against 0.23 µs for this one, and a fixed step has two;
// Table 1 steps take ≈ 95 µs on two threads, law B at 400 grains ≈ 30 µs.
// std::barrier (C++20) would do, but libstdc++ 12's spins only 16 times
// before it sleeps on a futex as well.
//
// Sketch (sense by generation): each thread reads the generation, then
// counts itself in; the last to arrive resets the count and publishes the
// next generation (release: everything written before any thread's arrival
// is visible to every thread after the barrier, as with an OpenMP barrier);
// the others spin on the generation with a pause, after kSpins rounds
// (≈ 20–50 µs: a descheduled partner on a loaded machine) yield the core
// kYields times, then nap kNap at a time, looking at the generation after
// each: nobody is woken, so no wake-up can be lost. (Until session 20 the
// waiters slept in std::atomic::wait and the last arriver called
// notify_all: a Table-1 run on two threads stopped for 409 s with both
// threads asleep at different barriers, until a debugger's attach woke
// them; libstdc++ 12's notify_all skips the futex wake when it sees no
// waiter counted, and that count and the generation are two variables: most
// likely a waiter just going to sleep was missed.)
#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace sprat {

class SpinBarrier {
 public:
  static constexpr int kSpins = 2000;
  static constexpr int kYields = 2000;
  static constexpr std::chrono::microseconds kNap{50};

  SpinBarrier() = default;
  // A world that owns one can move; no thread waits at a barrier then, so
  // the copy starts afresh.
  SpinBarrier(const SpinBarrier&) {}
  SpinBarrier& operator=(const SpinBarrier&) { return *this; }

  // Every thread of the team calls it, `threads` the team's size.
  void wait(int threads) {
    const std::uint32_t generation = generation_.load(std::memory_order_relaxed);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == threads - 1) {
      arrived_.store(0, std::memory_order_relaxed);
      generation_.store(generation + 1, std::memory_order_release);
      return;
    }
    const auto passed = [&] { return generation_.load(std::memory_order_acquire) != generation; };
    for (int k = 0; k < kSpins; ++k) {
      if (passed()) return;
      relax();
    }
    for (int k = 0; k < kYields; ++k) {
      if (passed()) return;
      std::this_thread::yield();
    }
    while (!passed()) std::this_thread::sleep_for(kNap);
  }

 private:
  static void relax() {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#endif
  }
  // On separate cache lines: the arrivals write one, the waiters read the other.
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<std::uint32_t> generation_{0};
};

}  // namespace sprat
