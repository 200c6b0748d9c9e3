#include "core/verdict.h"

namespace slowmark {

std::string Verdict::Line(const std::string& step, int landmark, const std::string& name) const {
  std::string s = step + ": landmark " + std::to_string(landmark) + (name.empty() ? "" : " (" + name + ")") + ": " +
                  LevelName() + ": " + reason;
  if (!suggestion.empty()) s += "; " + suggestion;
  return s;
}

nlohmann::json Verdict::ToJson() const {
  return {{"verdict", LevelName()}, {"reason", reason}, {"suggestion", suggestion}};
}

Verdict Verdict::Worst(const std::vector<Verdict>& verdicts) {
  Verdict worst;
  std::string reasons;
  for (const Verdict& v : verdicts) {
    if (int(v.level) > int(worst.level)) worst = v;
    reasons += (reasons.empty() ? "" : "; ") + v.reason;
  }
  if (worst.ok()) worst.reason = reasons;
  return worst;
}

}  // namespace slowmark
