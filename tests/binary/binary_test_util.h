// Helpers shared by the tests of localize/binary.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <random>
#include <string>

#include "localize/binary/binary_code.h"
#include "core/model_folder.h"

namespace slowmark::binary::testing {

// A fresh folder per test under the temp directory, removed afterwards.
inline std::filesystem::path TestDir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() /
             ("slowmark_binary_" + std::string(info->test_suite_name()) + "_" + info->name() +
              "_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Flips each of the low `bits` bits of `code` with probability p.
inline Code FlipBits(Code code, int bits, double p, std::mt19937_64& rng) {
  std::bernoulli_distribution flip(p);
  for (int b = 0; b < bits; ++b)
    if (flip(rng)) code ^= Code(1) << b;
  return code;
}

// The bytes and metadata an object writes under `prefix` (for bit-exact round trips).
template <typename T>
std::pair<std::string, std::string> Serialized(const T& object, const std::string& prefix) {
  ModelWriter w("test");
  object.Write(w, prefix);
  return {w.SerializeArrays(), w.meta().dump()};
}

}  // namespace slowmark::binary::testing
