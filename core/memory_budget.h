#pragma once
// The memory budget of one command (`slowmark --max-memory GB`, docs/formats.md "Ranges and
// limits"): where a computation's peak memory is predictable from its input sizes, it is
// estimated before anything is allocated and refused above the budget, with the estimate and
// what to do, instead of growing until the machine swaps or the kernel kills the process.
//
// The default budget is 80 % of the machine's physical memory. Estimates count the large
// buffers only (matrices, image stacks), so real use is a little higher.

#include <string>

namespace slowmark {

// The budget in bytes (> 0).
double MemoryBudget();
// Sets the budget; bytes must be finite and > 0 (throws UsageError otherwise).
void SetMemoryBudget(double bytes);
// The default: 80 % of physical memory (sysconf), or 4 GB where it cannot be read.
double DefaultMemoryBudget();

// Throws Error when `bytes` exceeds the budget: "<what> needs about X GB, above the memory
// budget of Y GB (--max-memory); <advice>".
void CheckMemory(double bytes, const std::string& what, const std::string& advice);

// "1.5 GB": bytes in decimal gigabytes with two significant digits.
std::string FormatGigabytes(double bytes);

}  // namespace slowmark
