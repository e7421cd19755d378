// Counts every operator new of the test binary while counting is on (the
// replacement operators live in allocation_counter.cpp).
#pragma once

namespace fg::test {

void start_counting_allocations();
// Stops counting; returns the allocations since the start.
long stop_counting_allocations();

}  // namespace fg::test
