// Test support: a Dispatcher with its targets' shared parts (DispatchSlot, release ring) on the
// heap, 64-byte aligned as in a pipeline region, and the process side (DispatchInbox) of each.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#include "rt/dispatch/dispatcher.hpp"

namespace reflex::dispatch {

/// A dispatcher's targets with their shm parts on the heap (64-byte aligned like in a region).
struct Bench {
  std::vector<DispatchSlot*> slots;
  std::vector<void*> ring_mem;
  std::vector<std::unique_ptr<SpscRing<Release>>> rings;
  Dispatcher d;
  explicit Bench(OverloadPolicy p = OverloadPolicy::skip) : d(p) {}
  ~Bench() {
    for (auto* s : slots) std::free(s);
    for (auto* m : ring_mem) std::free(m);
  }
  std::size_t add(std::uint32_t period, std::uint32_t phase, std::size_t capacity = 8, TimingMailbox* timing = nullptr) {
    auto* s = new (std::aligned_alloc(64, sizeof(DispatchSlot))) DispatchSlot{};
    slots.push_back(s);
    const auto bytes = (SpscRing<Release>::bytes_for(capacity) + 63) / 64 * 64;
    ring_mem.push_back(std::aligned_alloc(64, bytes));
    rings.push_back(std::make_unique<SpscRing<Release>>(*SpscRing<Release>::create(ring_mem.back(), bytes, capacity)));
    Target t;
    t.period = period;
    t.phase = phase;
    t.slot = s;
    t.ring = rings.back().get();
    t.timing = timing;
    EXPECT_TRUE(d.add(t));
    return slots.size() - 1;
  }
  DispatchInbox inbox(std::size_t i) {
    return DispatchInbox(*slots[i], *SpscRing<Release>::attach(ring_mem[i], (SpscRing<Release>::bytes_for(rings[i]->capacity()) + 63) / 64 * 64));
  }
};

}  // namespace reflex::dispatch
