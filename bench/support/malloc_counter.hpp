#pragma once
// Number of C allocation calls (malloc and friends) made by this thread from the code linked
// into the program, counted by bench/support/malloc_counter.cpp when the program is linked
// with -Wl,--wrap=malloc,....
#include <cstddef>

namespace rtmanip::bench {
std::size_t c_allocation_count() noexcept;
}  // namespace rtmanip::bench
