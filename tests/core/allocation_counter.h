#pragma once
/// \file
/// Counts heap allocations (global operator new) in a scope, to check the "allocates nothing"
/// claims of per-frame calls (STYLE.md rule 10). Linking allocation_counter.cpp into a test
/// binary replaces the global operator new/delete of that binary.

namespace hoi::test {

class AllocationCounter {
 public:
  AllocationCounter();   ///< starts counting from zero
  ~AllocationCounter();  ///< stops counting
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  /// Allocations since construction (all threads).
  long count() const;
};

}  // namespace hoi::test
