#pragma once
// Heap allocations counted by the replaced global operator new (allocation_counter.cpp, linked
// into the test binaries that check the real-time path). Count before and after the calls.
namespace tyrefric::testing {
long allocation_count() noexcept;
}  // namespace tyrefric::testing
