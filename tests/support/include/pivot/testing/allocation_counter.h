#pragma once
// Counts heap allocations, for tests of real-time contracts ("no allocation per cycle").
// Linking pivot_allocation_counter replaces the global operator new/delete of the test
// executable with counting versions; read the count before and after the calls under test.

namespace pivot::testing {

/// Number of operator new calls (all forms) in this process so far.
long AllocationCount();

/// The count as an object, for tests written against an atomic counter (`x.load()`).
struct AllocationCounter {
  long load() const { return AllocationCount(); }
};

}  // namespace pivot::testing
