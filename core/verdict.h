// A verdict on one landmark at one step of the pipeline (issue 22: "a verdict per landmark at
// every step"): ok, weak or unusable, why, and what to do about it. Each step prints one line
// per landmark (Line) and stores the verdicts in its output's metadata (ToJson).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace slowmark {

struct Verdict {
  enum class Level { kOk, kWeak, kUnusable };
  Level level = Level::kOk;
  std::string reason;      // what was measured, with the figures
  std::string suggestion;  // what the user can do; empty when ok

  static Verdict Ok(std::string reason) { return {Level::kOk, std::move(reason), ""}; }
  static Verdict Weak(std::string reason, std::string suggestion) {
    return {Level::kWeak, std::move(reason), std::move(suggestion)};
  }
  static Verdict Unusable(std::string reason, std::string suggestion) {
    return {Level::kUnusable, std::move(reason), std::move(suggestion)};
  }
  bool ok() const { return level == Level::kOk; }
  const char* LevelName() const { return level == Level::kOk ? "ok" : level == Level::kWeak ? "weak" : "unusable"; }
  // "<step>: landmark <id> (<name>): <level>: <reason>[; <suggestion>]"
  std::string Line(const std::string& step, int landmark, const std::string& name) const;
  nlohmann::json ToJson() const;  // {"verdict", "reason", "suggestion"}
  // The worst of several verdicts on one landmark (their reasons joined).
  static Verdict Worst(const std::vector<Verdict>& verdicts);
};

}  // namespace slowmark
