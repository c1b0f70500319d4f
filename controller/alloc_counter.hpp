// Counts heap allocations made by one thread while counting is on: ffrig-controller replaces
// the global operator new so that every task end reports the loop's allocations (0 in steady
// state is the contract; the integration tests check it).
#pragma once

namespace ffrig::rig {

/// Starts counting this thread's operator new calls from zero.
void begin_counting_allocations();
/// Stops counting; returns the calls since begin_counting_allocations().
long end_counting_allocations();

}  // namespace ffrig::rig
