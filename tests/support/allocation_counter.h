#pragma once
// Heap allocations seen by the test executable's replacement operator new (every plain, array
// and nothrow form, all on malloc/free so that no pair mixes this allocator with the library's:
// AddressSanitizer checks that new and delete match). Defined once per test executable in
// tests/hikz/allocation_counter.cpp; a test reads it before and after the code under test.
namespace test_support {
long allocations();
}  // namespace test_support
