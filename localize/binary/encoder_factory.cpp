#include "localize/binary/encoder_factory.h"

#include "core/error.h"
#include "localize/binary/lsh.h"
#include "localize/binary/rbm.h"

namespace slowmark::binary {

std::unique_ptr<CodeEncoder> ReadEncoder(const ModelReader& reader,
                                         const std::string& prefix) {
  const nlohmann::json& meta = reader.meta();
  const auto object = reader.Meta<nlohmann::json>(meta, prefix);
  const auto kind = reader.Meta<std::string>(object, "kind");
  if (kind == "semantic")
    return std::make_unique<SemanticHasher>(SemanticHasher::Read(reader, prefix));
  if (kind == "lsh") return std::make_unique<LshHasher>(LshHasher::Read(reader, prefix));
  throw Error((reader.dir() / "model.json").string() + ": field '" + prefix +
              ".kind': unknown encoder kind '" + kind + "'");
}

}  // namespace slowmark::binary
